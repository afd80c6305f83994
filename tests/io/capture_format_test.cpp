// The choice between a camera's YUYV and MJPEG, from what the driver offers.
#include "daemon/io/capture_format.hpp"

#include <gtest/gtest.h>
#include <linux/videodev2.h>

namespace toonface::io {
namespace {

constexpr std::uint32_t kYuyv = V4L2_PIX_FMT_YUYV, kMjpeg = V4L2_PIX_FMT_MJPEG;

// A typical USB 2 webcam at 1280x720: YUYV 10 fps, MJPEG 30 fps.
TEST(CaptureFormat, MjpegWhenOnlyItReachesTheRate) {
  EXPECT_EQ(choose_capture_format({{kYuyv, 1280, 720, 10}, {kMjpeg, 1280, 720, 30}}, 1280, 720, 30),
            1u);
}

TEST(CaptureFormat, YuyvWhenBothReachTheRate) {
  EXPECT_EQ(choose_capture_format({{kYuyv, 640, 480, 30}, {kMjpeg, 640, 480, 30}}, 640, 480, 30),
            0u);
  // 29.97 fps counts as 30.
  EXPECT_EQ(choose_capture_format({{kYuyv, 640, 480, 29.97}, {kMjpeg, 640, 480, 30}}, 640, 480, 30),
            0u);
}

// Some cameras have no YUYV mode at the size: the driver falls back to a
// smaller one, and the format that has the size wins even when slower.
TEST(CaptureFormat, TheRequestedSizeComesFirst) {
  EXPECT_EQ(
      choose_capture_format({{kYuyv, 640, 480, 30}, {kMjpeg, 1920, 1080, 15}}, 1920, 1080, 30), 1u);
}

TEST(CaptureFormat, TheFastestWhenNoneReachesTheRate) {
  EXPECT_EQ(
      choose_capture_format({{kYuyv, 1920, 1080, 5}, {kMjpeg, 1920, 1080, 15}}, 1920, 1080, 30),
      1u);
  EXPECT_EQ(
      choose_capture_format({{kYuyv, 1920, 1080, 20}, {kMjpeg, 1920, 1080, 15}}, 1920, 1080, 30),
      0u);
}

// Drivers without VIDIOC_ENUM_FRAMEINTERVALS (v4l2loopback) say nothing of
// the rate: the first offer, as before.
TEST(CaptureFormat, AnUnknownRateKeepsTheOrder) {
  EXPECT_EQ(choose_capture_format({{kYuyv, 640, 480, 0}, {kMjpeg, 640, 480, 30}}, 640, 480, 30),
            0u);
  EXPECT_EQ(choose_capture_format({{kMjpeg, 640, 480, 0}}, 640, 480, 30), 0u);
}

}  // namespace
}  // namespace toonface::io
