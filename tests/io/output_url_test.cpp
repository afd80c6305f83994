#include <gtest/gtest.h>

#include "daemon/io/sink.hpp"

namespace toonface::io {
namespace {

TEST(ParseOutputUrl, FilesByExtension) {
  for (const std::string url : {"out.mp4", "/tmp/a/b.MKV", "rel/dir/clip.mkv"}) {
    auto spec = parse_output_url(url);
    ASSERT_TRUE(spec.ok()) << url << ": " << spec.error().message;
    EXPECT_EQ(spec->kind, SinkKind::kFile) << url;
    EXPECT_EQ(spec->target, url);
  }
}

TEST(ParseOutputUrl, Rtp) {
  auto spec = parse_output_url("rtp://127.0.0.1:5004");
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  EXPECT_EQ(spec->kind, SinkKind::kRtp);
  EXPECT_EQ(spec->target, "rtp://127.0.0.1:5004");
  auto ipv6 = parse_output_url("rtp://[::1]:6000");
  ASSERT_TRUE(ipv6.ok()) << ipv6.error().message;
  EXPECT_EQ(ipv6->kind, SinkKind::kRtp);
}

TEST(ParseOutputUrl, V4l2) {
  auto spec = parse_output_url("v4l2:/dev/video10");
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  EXPECT_EQ(spec->kind, SinkKind::kV4l2);
  EXPECT_EQ(spec->target, "/dev/video10");
}

TEST(ParseOutputUrl, RejectsWithOneLineErrorNamingTheUrl) {
  for (const std::string url :
       {"ftp://x", "out.avi", "out", "rtp://host", "rtp://:5004", "rtp://h:0", "rtp://h:65536",
        "rtp://h:12ab", "rtp://h:", "rtp://h:-5", "v4l2:", "v4l2:video0", "http://a/b.mp4", ".mp4",
        "dir/.mkv", "rtp://::1:5004"}) {
    auto spec = parse_output_url(url);
    ASSERT_FALSE(spec.ok()) << url << " was accepted";
    const std::string& message = spec.error().message;
    EXPECT_EQ(message.rfind(url + ":", 0), 0u) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  EXPECT_FALSE(parse_output_url("").ok());
}

TEST(ParseOutputUrl, UnknownSchemeMessageListsTheChoices) {
  auto spec = parse_output_url("ftp://x");
  ASSERT_FALSE(spec.ok());
  EXPECT_EQ(spec.error().message,
            "ftp://x: unknown output scheme (use a .mp4/.mkv path, rtp://HOST:PORT or "
            "v4l2:/dev/videoN)");
}

}  // namespace
}  // namespace toonface::io
