// No V4L2 device exists on the build machine (no media support in its
// kernel); these tests cover the refusals that need none.
#include <gtest/gtest.h>

#include <fstream>

#include "daemon/io/source.hpp"
#include "tests/io/io_test_util.hpp"

namespace toonface::io {
namespace {

TEST(V4l2Source, MissingDeviceNamesIt) {
  auto source = open_v4l2_source("/dev/video_toonface_missing", {});
  ASSERT_FALSE(source.ok());
  EXPECT_EQ(source.error().message, "/dev/video_toonface_missing: No such file or directory");
}

TEST(V4l2Source, RefusesRegularFile) {
  testing::TempDir dir;
  const auto path = dir.path() / "video0";
  std::ofstream(path) << "not a camera";
  auto source = open_v4l2_source(path.string(), {});
  ASSERT_FALSE(source.ok());
  EXPECT_EQ(source.error().message, path.string() + ": not a character device");
}

TEST(V4l2Source, RefusesCharDeviceThatIsNotV4l2) {
  auto source = open_v4l2_source("/dev/null", {});
  ASSERT_FALSE(source.ok());
  EXPECT_EQ(source.error().message, "/dev/null: not a V4L2 capture device");
}

}  // namespace
}  // namespace toonface::io
