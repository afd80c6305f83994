// toonface's V4L2 input against vivid, inside the qemu guest (run by
// tests/v4l2/guest.sh, never on the build machine: it has no /dev/video*).
// TF_VIVID_CAPTURE names vivid's capture node with its webcam input selected.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "daemon/io/frame.hpp"
#include "daemon/io/source.hpp"

namespace toonface::io {
namespace {

constexpr int kFrames = 45;

std::string capture_device() {
  const char* env = std::getenv("TF_VIVID_CAPTURE");
  return env != nullptr ? env : "";
}

// The formats the device lists, asked directly rather than through toonface.
std::vector<std::uint32_t> offered_formats(const std::string& device) {
  std::vector<std::uint32_t> formats;
  const int fd = ::open(device.c_str(), O_RDWR);
  if (fd < 0) return formats;
  v4l2_fmtdesc desc{};
  desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  for (desc.index = 0; ::ioctl(fd, VIDIOC_ENUM_FMT, &desc) == 0; ++desc.index)
    formats.push_back(desc.pixelformat);
  ::close(fd);
  return formats;
}

struct Bgr {
  int b, g, r;
};

Bgr pixel_at(const Frame& frame, int x, int y) {
  const std::uint8_t* p = frame.pixels.data() +
                          static_cast<std::ptrdiff_t>(y) * frame.stride_bytes +
                          static_cast<std::ptrdiff_t>(x) * 3;
  return {p[0], p[1], p[2]};
}

struct Size {
  int width_px, height_px;
};

class VividCapture : public ::testing::TestWithParam<Size> {};

// vivid's default pattern is 75% colour bars: white, yellow, cyan, green,
// magenta, red, blue, black, left to right. Sampling the bars' centres on
// the middle row (vivid's text is on the top rows) checks the YUYV->BGR
// conversion, channel order included, and that the whole width arrived.
TEST_P(VividCapture, DeliversColourBarsWithDriverTimestamps) {
  const std::string device = capture_device();
  ASSERT_FALSE(device.empty()) << "TF_VIVID_CAPTURE is not set (run this inside the v4l2 rig)";
  const Size size = GetParam();
  V4l2SourceOptions options;
  options.width_px = size.width_px;
  options.height_px = size.height_px;
  options.fps = 30;
  options.timeout_ms = 3000;
  auto opened = open_v4l2_source(device, options);
  ASSERT_TRUE(opened.ok()) << opened.error().message;
  FrameSource& source = *opened.value();
  EXPECT_EQ(source.info().width_px, size.width_px);
  EXPECT_EQ(source.info().height_px, size.height_px);
  ASSERT_GT(source.info().fps, 0);
  const double interval_us = 1e6 / source.info().fps;
  EXPECT_NE(source.info().description.find("YUYV"), std::string::npos) << source.info().description;

  FramePool pool(3, static_cast<std::size_t>(size.width_px) * size.height_px * 3);
  std::vector<std::int64_t> times;
  std::vector<std::uint64_t> sequences;
  for (int i = 0; i < kFrames; ++i) {
    auto read = source.read(pool);
    ASSERT_TRUE(read.ok()) << "frame " << i << ": " << read.error().message;
    ASSERT_TRUE(read.value().has_value()) << "a camera never ends";
    const Frame& frame = *read.value();
    ASSERT_EQ(frame.width_px, size.width_px);
    ASSERT_EQ(frame.height_px, size.height_px);
    times.push_back(frame.capture_time_us);
    sequences.push_back(frame.sequence);
    if (i == kFrames - 1) {
      const int y = size.height_px / 2;
      auto bar = [&](int index) {
        return pixel_at(frame, (2 * index + 1) * size.width_px / 16, y);
      };
      const Bgr white = bar(0), yellow = bar(1), cyan = bar(2), red = bar(5), blue = bar(6),
                black = bar(7);
      EXPECT_GT(white.r, 150) << "white bar";
      EXPECT_GT(white.b, 150) << "white bar";
      EXPECT_GT(yellow.r, 150) << "yellow bar";
      EXPECT_LT(yellow.b, 60) << "yellow bar";
      EXPECT_LT(cyan.r, 60) << "cyan bar";
      EXPECT_GT(cyan.b, 150) << "cyan bar";
      EXPECT_GT(red.r, 150) << "red bar";
      EXPECT_LT(red.b, 60) << "red bar";
      EXPECT_GT(blue.b, 150) << "blue bar";
      EXPECT_LT(blue.r, 60) << "blue bar";
      EXPECT_LT(black.r + black.g + black.b, 60) << "black bar";
    }
  }
  // Under emulation the guest may miss frames; the driver's sequence numbers
  // say which, and each timestamp must sit where its sequence number puts it
  // on the nominal frame grid. vivid stamps a buffer when its thread fills
  // it, and the very first fill after STREAMON may come late, so the grid is
  // anchored at the median offset and frame 0 only has to come first. A
  // fill can come late by more than half a frame when the emulated guest is
  // descheduled (23.8 ms at 25 fps seen on a loaded 2-core host), so the
  // bound is one interval: the sequence numbers already say which slot.
  EXPECT_EQ(times.front(), 0);
  std::uint64_t gaps = 0;
  std::vector<double> offsets_us;
  for (std::size_t i = 1; i < times.size(); ++i) {
    ASSERT_GT(sequences[i], sequences[i - 1]) << "frame " << i;
    ASSERT_GT(times[i], times[i - 1]) << "frame " << i;
    gaps += sequences[i] - sequences[i - 1] - 1;
    offsets_us.push_back(static_cast<double>(times[i]) -
                         static_cast<double>(sequences[i]) * interval_us);
  }
  std::vector<double> sorted = offsets_us;
  std::sort(sorted.begin(), sorted.end());
  const double median_offset_us = sorted[sorted.size() / 2];
  double worst_jitter_us = 0;
  for (std::size_t i = 0; i < offsets_us.size(); ++i) {
    const double jitter_us = offsets_us[i] - median_offset_us;
    worst_jitter_us = std::max(worst_jitter_us, std::abs(jitter_us));
    EXPECT_LT(std::abs(jitter_us), interval_us)
        << "frame " << i + 1 << " (sequence " << sequences[i + 1] << ") is off the frame grid";
  }
  // The rate the timestamps show, end to end, is the one the driver granted.
  const double measured_interval_us = static_cast<double>(times.back() - times[1]) /
                                      static_cast<double>(sequences.back() - sequences[1]);
  EXPECT_NEAR(measured_interval_us, interval_us, interval_us * 0.05);
  std::cout << "[ info ] " << source.info().description << ": " << kFrames << " frames, " << gaps
            << " dropped by the driver, measured interval " << measured_interval_us
            << " us, worst jitter " << worst_jitter_us << " us\n";
  EXPECT_LT(gaps, static_cast<std::uint64_t>(kFrames)) << "more frames lost than delivered";
}

INSTANTIATE_TEST_SUITE_P(Sizes, VividCapture, ::testing::Values(Size{640, 480}, Size{1280, 720}),
                         [](const ::testing::TestParamInfo<Size>& info) {
                           return std::to_string(info.param.width_px) + "x" +
                                  std::to_string(info.param.height_px);
                         });

// toonface takes MJPEG where a camera offers it; vivid's capture lists only
// uncompressed formats, so this records that instead of pretending.
TEST(VividCaptureMjpeg, OpensWhenOffered) {
  const std::string device = capture_device();
  ASSERT_FALSE(device.empty()) << "TF_VIVID_CAPTURE is not set (run this inside the v4l2 rig)";
  const auto formats = offered_formats(device);
  ASSERT_FALSE(formats.empty()) << device << " lists no formats";
  const bool has_yuyv =
      std::find(formats.begin(), formats.end(), V4L2_PIX_FMT_YUYV) != formats.end();
  EXPECT_TRUE(has_yuyv);
  if (std::find(formats.begin(), formats.end(), V4L2_PIX_FMT_MJPEG) == formats.end())
    GTEST_SKIP() << "vivid offers no MJPEG (" << formats.size() << " formats listed)";
  auto opened = open_v4l2_source(device, V4l2SourceOptions{});
  ASSERT_TRUE(opened.ok()) << opened.error().message;
}

}  // namespace
}  // namespace toonface::io
