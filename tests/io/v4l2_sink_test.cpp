#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "daemon/io/sink.hpp"
#include "tests/io/io_test_util.hpp"

namespace toonface::io {
namespace {

TEST(V4l2LoopbackSink, RefusesMissingPathAndCreatesNothing) {
  testing::TempDir dir;
  const auto path = dir.path() / "video42";
  auto spec = parse_output_url("v4l2:" + path.string());
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  auto sink = open_sink(*spec, SinkOptions{});
  ASSERT_FALSE(sink.ok());
  EXPECT_EQ(sink.error().message, path.string() + ": No such file or directory");
  EXPECT_FALSE(std::filesystem::exists(path)) << "the sink created " << path;
}

TEST(V4l2LoopbackSink, RefusesRegularFileAndLeavesItAlone) {
  testing::TempDir dir;
  const auto path = dir.path() / "video10";
  std::ofstream(path) << "keep";
  auto sink = open_sink(OutputSpec{SinkKind::kV4l2, path.string()}, SinkOptions{});
  ASSERT_FALSE(sink.ok());
  EXPECT_EQ(sink.error().message,
            path.string() + ": not a character device (is v4l2loopback loaded?)");
  EXPECT_EQ(testing::read_text(path), "keep");
}

TEST(V4l2LoopbackSink, RefusesCharDeviceThatIsNotV4l2) {
  SinkOptions options;
  options.v4l2_format = V4l2OutputFormat::kI420;
  auto sink = open_sink(OutputSpec{SinkKind::kV4l2, "/dev/null"}, options);
  ASSERT_FALSE(sink.ok());
  EXPECT_EQ(sink.error().message, "/dev/null: not a V4L2 device");
}

}  // namespace
}  // namespace toonface::io
