// toonface's V4L2 input against vivid, inside the qemu guest (run by
// tests/v4l2/guest.sh, never on the build machine: it has no /dev/video*).
// TF_VIVID_CAPTURE names vivid's capture node with its webcam input selected.
// LoopbackMjpeg captures MJPEG from a v4l2loopback device that ffmpeg feeds
// (TF_MJPEG_CAPTURE, TF_MJPEG_SIZE, TF_MJPEG_REFERENCE; see that test).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "daemon/io/frame.hpp"
#include "daemon/io/source.hpp"

namespace toonface::io {
namespace {

constexpr int kFrames = 45;

std::string env_or_empty(const char* name) {
  const char* env = std::getenv(name);
  return env != nullptr ? env : "";
}

std::string capture_device() {
  return env_or_empty("TF_VIVID_CAPTURE");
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

  FramePool pool(3, bgr24_frame_bytes(size.width_px, size.height_px));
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
  // How many the guest missed is a figure, not a check: every frame is
  // accounted for by the sequence numbers above, and how many a guest on a
  // busy host misses depends on the host (at 1280x720, 61 missed for 45
  // delivered at load 9; under 45 on a quieter one).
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

// Every kSampleStep-th pixel of every kSampleStep-th row, BGR: cheap enough
// to take from each frame inside the timed capture loop (1/64 of the
// pixels), and as good as the whole frame for telling a face clip's frames
// apart or spotting a wrong conversion.
constexpr int kSampleStep = 8;

std::vector<std::uint8_t> sample_bgr(const std::uint8_t* pixels, int width_px, int height_px,
                                     int stride_bytes) {
  std::vector<std::uint8_t> samples;
  samples.reserve(static_cast<std::size_t>(width_px / kSampleStep + 1) *
                  static_cast<std::size_t>(height_px / kSampleStep + 1) * 3);
  for (int y = kSampleStep / 2; y < height_px; y += kSampleStep) {
    const std::uint8_t* row = pixels + static_cast<std::ptrdiff_t>(y) * stride_bytes;
    for (int x = kSampleStep / 2; x < width_px; x += kSampleStep) {
      const std::uint8_t* p = row + static_cast<std::ptrdiff_t>(x) * 3;
      samples.insert(samples.end(), p, p + 3);
    }
  }
  return samples;
}

double mean_abs_diff(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  if (a.size() != b.size() || a.empty()) return std::numeric_limits<double>::infinity();
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    sum += static_cast<std::uint64_t>(std::abs(a[i] - b[i]));
  return static_cast<double>(sum) / static_cast<double>(a.size());
}

double env_number(const char* name, double fallback) {
  const std::string text = env_or_empty(name);
  return text.empty() ? fallback : std::strtod(text.c_str(), nullptr);
}

double thread_cpu_s() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// A webcam's MJPEG, from a v4l2loopback device that ffmpeg writes a looped
// MJPEG clip into (-c:v copy: the JPEGs in the file are the frames on the
// device). guest.sh sets TF_MJPEG_CAPTURE (the device), TF_MJPEG_SIZE (WxH)
// and TF_MJPEG_REFERENCE: the clip's frames as ffmpeg decodes them on the
// host, raw BGR24, one after the other, in the clip's order.
//   - toonface negotiates MJPEG at that size (nothing else is offered);
//   - every captured frame is one of the clip's: its mean absolute
//     difference from the nearest reference frame, over a grid of samples,
//     is at most TF_MJPEG_MAX_DIFF (default 2 of 255; the same JPEG decoded
//     by the same libavcodec differs only by the YUV->BGR rounding), and the
//     clip's frames are far enough apart for that to single one out;
//   - the frames come in the clip's order: from one frame to the next the
//     reference index moves as far as the driver's sequence number does
//     (a stale, repeated or reordered buffer fails);
// It reads TF_MJPEG_FRAMES frames (default 150) or for TF_MJPEG_SECONDS
// (default 10) after the first, whichever comes first, at least 10.
//   - capture keeps up: the frames delivered per second of wall time from
//     the first to the last are at least TF_MJPEG_MIN_FPS (the clip plays
//     at 30; unset or 0: measured and reported, not judged). What the
//     writer managed meanwhile is reported from the sequence numbers, and
//     the CPU time per frame (the MJPEG decode and the conversion to BGR)
//     from this thread's clock.
TEST(LoopbackMjpeg, CapturesTheClipInOrderInRealTime) {
  const std::string device = env_or_empty("TF_MJPEG_CAPTURE");
  if (device.empty())
    GTEST_SKIP() << "TF_MJPEG_CAPTURE is not set (guest.sh's mjpeg group sets it)";
  const std::string size_text = env_or_empty("TF_MJPEG_SIZE");
  const std::string reference_path = env_or_empty("TF_MJPEG_REFERENCE");
  Size size{};
  ASSERT_EQ(std::sscanf(size_text.c_str(), "%dx%d", &size.width_px, &size.height_px), 2)
      << "TF_MJPEG_SIZE is not WxH: " << size_text;
  const int frames_wanted = static_cast<int>(env_number("TF_MJPEG_FRAMES", 150));
  const double seconds_at_most = env_number("TF_MJPEG_SECONDS", 10);
  const double min_fps = env_number("TF_MJPEG_MIN_FPS", 0);
  const double max_diff = env_number("TF_MJPEG_MAX_DIFF", 2);

  // The reference frames, sampled before the capture starts.
  const std::size_t frame_bytes = static_cast<std::size_t>(size.width_px) * size.height_px * 3;
  std::vector<std::vector<std::uint8_t>> references;
  {
    std::ifstream in(reference_path, std::ios::binary);
    ASSERT_TRUE(in) << "cannot read TF_MJPEG_REFERENCE " << reference_path;
    std::vector<std::uint8_t> frame(frame_bytes);
    while (
        in.read(reinterpret_cast<char*>(frame.data()), static_cast<std::streamsize>(frame_bytes)))
      references.push_back(
          sample_bgr(frame.data(), size.width_px, size.height_px, size.width_px * 3));
  }
  ASSERT_GE(references.size(), 2u)
      << reference_path << " holds fewer than 2 frames of " << size_text;
  const std::size_t clip_frames = references.size();
  // The content must tell its frames apart by more than the tolerance.
  double nearest_other = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < clip_frames; ++i)
    for (std::size_t j = i + 1; j < clip_frames; ++j)
      nearest_other = std::min(nearest_other, mean_abs_diff(references[i], references[j]));
  ASSERT_GT(nearest_other, 3 * max_diff)
      << "the clip's frames are too alike to tell apart within " << max_diff;

  const auto formats = offered_formats(device);
  ASSERT_NE(std::find(formats.begin(), formats.end(), V4L2_PIX_FMT_MJPEG), formats.end())
      << device << " does not offer MJPEG (" << formats.size() << " formats listed)";

  V4l2SourceOptions options;
  options.width_px = size.width_px;
  options.height_px = size.height_px;
  options.fps = 30;
  options.timeout_ms = 3000;
  auto opened = open_v4l2_source(device, options);
  ASSERT_TRUE(opened.ok()) << opened.error().message;
  FrameSource& source = *opened.value();
  const std::string description = source.info().description;
  ASSERT_NE(description.find("MJPG " + size_text), std::string::npos)
      << "MJPEG at " << size_text << " not negotiated: " << description;
  ASSERT_EQ(source.info().width_px, size.width_px);
  ASSERT_EQ(source.info().height_px, size.height_px);

  FramePool pool(3, frame_bytes);
  std::vector<std::vector<std::uint8_t>> samples;
  std::vector<std::uint64_t> sequences;
  samples.reserve(static_cast<std::size_t>(frames_wanted));
  using Clock = std::chrono::steady_clock;
  Clock::time_point first{}, last{};
  double cpu_first_s = 0, cpu_last_s = 0;
  for (int i = 0; i < frames_wanted; ++i) {
    auto read = source.read(pool);
    ASSERT_TRUE(read.ok()) << "frame " << i << ": " << read.error().message;
    ASSERT_TRUE(read.value().has_value()) << "a camera never ends";
    const Frame& frame = *read.value();
    ASSERT_EQ(frame.width_px, size.width_px);
    ASSERT_EQ(frame.height_px, size.height_px);
    // The clock runs from the first frame's arrival: the time to the first
    // frame is the device's start, not the capture's rate.
    if (i == 0) {
      first = Clock::now();
      cpu_first_s = thread_cpu_s();
    }
    samples.push_back(
        sample_bgr(frame.pixels.data(), frame.width_px, frame.height_px, frame.stride_bytes));
    sequences.push_back(frame.sequence);
    last = Clock::now();
    if (std::chrono::duration<double>(last - first).count() >= seconds_at_most) break;
  }
  cpu_last_s = thread_cpu_s();
  ASSERT_GE(samples.size(), 10u) << "fewer than 10 frames within " << seconds_at_most << " s";

  // Content and order.
  double worst_diff = 0;
  int out_of_order = 0;
  std::size_t previous_index = 0;
  std::ostringstream problems;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    std::size_t best_index = 0;
    for (std::size_t r = 0; r < clip_frames; ++r) {
      const double diff = mean_abs_diff(samples[i], references[r]);
      if (diff < best) {
        best = diff;
        best_index = r;
      }
    }
    worst_diff = std::max(worst_diff, best);
    EXPECT_LE(best, max_diff) << "frame " << i << " (sequence " << sequences[i]
                              << ") is not the clip's: nearest reference " << best_index
                              << " differs by " << best;
    if (i > 0) {
      const std::uint64_t step = sequences[i] - sequences[i - 1];
      const std::size_t expected = (previous_index + step) % clip_frames;
      if (best_index != expected) {
        ++out_of_order;
        problems << " frame " << i << ": reference " << best_index << ", expected " << expected
                 << " (sequence step " << step << ");";
      }
    }
    previous_index = best_index;
  }
  EXPECT_EQ(out_of_order, 0) << "frames not in the clip's order:" << problems.str();

  // Rate.
  const double wall_s = std::chrono::duration<double>(last - first).count();
  const auto delivered = static_cast<double>(samples.size() - 1);
  const double fps = wall_s > 0 ? delivered / wall_s : 0;
  const std::uint64_t written = sequences.back() - sequences.front();
  const double writer_fps = wall_s > 0 ? static_cast<double>(written) / wall_s : 0;
  const double cpu_ms = delivered > 0 ? (cpu_last_s - cpu_first_s) * 1000 / delivered : 0;
  std::ostringstream info;
  info << std::fixed << std::setprecision(1) << description << ": " << samples.size() << " frames, "
       << fps << " fps over " << std::setprecision(2) << wall_s << " s" << std::setprecision(1)
       << " (writer " << writer_fps << " fps, " << (written - static_cast<std::uint64_t>(delivered))
       << " frames skipped), " << cpu_ms << " ms CPU per frame; worst mean diff "
       << std::setprecision(2) << worst_diff
       << " to its reference frame (frames of the clip differ by >= " << nearest_other << ")";
  std::cout << "[ info ] " << info.str() << "\n";
  if (min_fps > 0) {
    EXPECT_GE(fps, min_fps) << "capture does not keep up: " << info.str();
  }
}

}  // namespace
}  // namespace toonface::io
