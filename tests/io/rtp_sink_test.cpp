// H.264/RTP against a real receiver: ffmpeg reads the SDP the sink wrote and
// decodes what arrives on loopback UDP.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "daemon/io/sink.hpp"
#include "tests/io/io_test_util.hpp"

namespace toonface::io {
namespace {

constexpr int kFps = 30;
constexpr int kFrames = 90;

struct Receiver {
  std::unique_ptr<testing::ChildProcess> process;
  std::filesystem::path frames_path;
  std::filesystem::path log_path;
};

// framemd5 writes one line per decoded frame, so the count is exact.
Receiver start_receiver(const std::filesystem::path& dir, const std::string& sdp_path,
                        const std::string& name) {
  Receiver receiver;
  receiver.frames_path = dir / (name + ".framemd5");
  receiver.log_path = dir / (name + ".log");
  receiver.process = std::make_unique<testing::ChildProcess>(
      std::vector<std::string>{"ffmpeg", "-nostdin", "-hide_banner", "-loglevel", "error",
                               "-protocol_whitelist", "file,udp,rtp", "-listen_timeout", "2", "-i",
                               sdp_path, "-an", "-f", "framemd5", receiver.frames_path.string()},
      receiver.log_path);
  return receiver;
}

int decoded_frames(const Receiver& receiver, std::string& dimensions) {
  std::istringstream lines(testing::read_text(receiver.frames_path));
  std::string line;
  int frames = 0;
  while (std::getline(lines, line)) {
    if (line.rfind("#dimensions", 0) == 0) dimensions = line;
    if (!line.empty() && line[0] != '#') ++frames;
  }
  return frames;
}

bool wait_for_port(int port, std::chrono::milliseconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    if (testing::udp_port_bound(port)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

struct RtpFixture {
  testing::TempDir dir;
  int port = testing::free_even_udp_port();
  std::string sdp_path = (dir.path() / "stream.sdp").string();
  std::string url = "rtp://127.0.0.1:" + std::to_string(port);
};

// Streams frames [begin, end) at real-time pace (pacing only, not asserted).
void stream_frames(FrameSink& sink, int begin, int end,
                   std::chrono::steady_clock::time_point origin) {
  testing::SquareFrames card;
  for (int k = begin; k < end; ++k) {
    std::this_thread::sleep_until(origin + std::chrono::microseconds(k * 1'000'000LL / kFps));
    const auto pixels = card.render(k);
    Status written = sink.write(card.view(pixels), k * 1'000'000LL / kFps);
    ASSERT_TRUE(written.ok()) << written.error().message;
  }
}

TEST(RtpSink, SdpIsWrittenOnOpenWithParameterSets) {
  RtpFixture f;
  ASSERT_GT(f.port, 0);
  auto spec = parse_output_url(f.url);
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  SinkOptions options;
  options.sdp_path = f.sdp_path;
  auto sink = open_sink(*spec, options);
  ASSERT_TRUE(sink.ok()) << sink.error().message;
  const std::string sdp = testing::read_text(f.sdp_path);
  EXPECT_NE(sdp.find("m=video " + std::to_string(f.port) + " RTP/AVP 96"), std::string::npos)
      << sdp;
  EXPECT_NE(sdp.find("c=IN IP4 127.0.0.1"), std::string::npos) << sdp;
  EXPECT_NE(sdp.find("a=rtpmap:96 H264/90000"), std::string::npos) << sdp;
  EXPECT_NE(sdp.find("sprop-parameter-sets="), std::string::npos) << sdp;
  EXPECT_NE(sdp.find("packetization-mode=1"), std::string::npos) << sdp;
  EXPECT_TRUE((*sink)->close().ok());
}

// Symlinks planted where the SDP goes, at the old fixed temporary name and at
// the SDP's own: neither is followed, and nothing but the SDP is left.
TEST(RtpSink, TheSdpIsNeverWrittenThroughAPlantedSymlink) {
  RtpFixture f;
  ASSERT_GT(f.port, 0);
  namespace fs = std::filesystem;
  const fs::path victim = f.dir.path() / "victim";
  const fs::path other_victim = f.dir.path() / "other_victim";
  std::ofstream(victim) << "precious\n";
  std::ofstream(other_victim) << "precious too\n";
  fs::create_symlink(victim, f.sdp_path + ".tmp");
  fs::create_symlink(other_victim, f.sdp_path);
  SinkOptions options;
  options.sdp_path = f.sdp_path;
  auto sink = open_sink(OutputSpec{SinkKind::kRtp, f.url}, options);
  ASSERT_TRUE(sink.ok()) << sink.error().message;
  EXPECT_TRUE((*sink)->close().ok());
  EXPECT_EQ(testing::read_text(victim), "precious\n");
  EXPECT_EQ(testing::read_text(other_victim), "precious too\n");
  EXPECT_FALSE(fs::is_symlink(f.sdp_path)) << "the SDP was written through the symlink";
  EXPECT_NE(testing::read_text(f.sdp_path).find("a=rtpmap:96 H264/90000"), std::string::npos);
  EXPECT_EQ(fs::status(f.sdp_path).permissions() & fs::perms::all, fs::perms(0644));
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(f.dir.path())) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 4u) << "a temporary file was left (beside the SDP, the planted link and "
                            "the two victims)";
}

TEST(RtpSink, RequiresSdpPath) {
  auto sink = open_sink(OutputSpec{SinkKind::kRtp, "rtp://127.0.0.1:5004"}, SinkOptions{});
  ASSERT_FALSE(sink.ok());
  EXPECT_EQ(sink.error().message, "rtp://127.0.0.1:5004: RTP output needs an SDP path");
}

TEST(RtpSink, FfmpegReceiverDecodesTheStream) {
  RtpFixture f;
  ASSERT_GT(f.port, 0);
  SinkOptions options;
  options.sdp_path = f.sdp_path;
  auto sink = open_sink(OutputSpec{SinkKind::kRtp, f.url}, options);
  ASSERT_TRUE(sink.ok()) << sink.error().message;
  ASSERT_FALSE(testing::udp_port_bound(f.port)) << "the sink itself holds UDP " << f.port;
  Receiver receiver = start_receiver(f.dir.path(), f.sdp_path, "full");
  ASSERT_TRUE(receiver.process->started());
  // Readiness, not a delay: packets sent before the receiver binds are lost.
  ASSERT_TRUE(wait_for_port(f.port, std::chrono::seconds(10)))
      << "ffmpeg never bound UDP " << f.port << ": " << testing::read_text(receiver.log_path);

  stream_frames(**sink, 0, kFrames, std::chrono::steady_clock::now());
  ASSERT_TRUE((*sink)->close().ok());
  receiver.process->wait(3000);  // then SIGINT: ffmpeg only gives up after 10 s without packets

  std::string dimensions;
  const int frames = decoded_frames(receiver, dimensions);
  std::printf("[ figures  ] RTP receiver decoded %d of %d frames\n", frames, kFrames);
  EXPECT_GE(frames, kFrames * 9 / 10) << testing::read_text(receiver.log_path);
  EXPECT_LE(frames, kFrames);
  EXPECT_EQ(dimensions, "#dimensions 0: 640x480");
}

TEST(RtpSink, LateReceiverWithoutSpropStartsDecodingWithinAGop) {
  RtpFixture f;
  ASSERT_GT(f.port, 0);
  SinkOptions options;
  options.sdp_path = f.sdp_path;
  auto sink = open_sink(OutputSpec{SinkKind::kRtp, f.url}, options);
  ASSERT_TRUE(sink.ok()) << sink.error().message;
  const auto origin = std::chrono::steady_clock::now();
  constexpr int kJoinAt = 40;       // past the first keyframe, mid-GOP
  constexpr int kLateFrames = 150;  // the receiver's probing may cost the last few
  stream_frames(**sink, 0, kJoinAt, origin);
  // Without the SDP's sprop-parameter-sets the receiver can only decode if
  // SPS/PPS also travel in-band before keyframes.
  std::string sdp = testing::read_text(f.sdp_path);
  const auto sprop = sdp.find("; sprop-parameter-sets=");
  ASSERT_NE(sprop, std::string::npos) << sdp;
  sdp.erase(sprop, sdp.find_first_of(";\r\n", sprop + 1) - sprop);
  ASSERT_EQ(sdp.find("sprop"), std::string::npos) << sdp;
  const auto bare_sdp = f.dir.path() / "no_sprop.sdp";
  std::ofstream(bare_sdp) << sdp;
  Receiver receiver = start_receiver(f.dir.path(), bare_sdp.string(), "late");
  // It joins when it binds: frames sent before that are not its to lose.
  ASSERT_TRUE(wait_for_port(f.port, std::chrono::seconds(10)))
      << "ffmpeg never bound UDP " << f.port << ": " << testing::read_text(receiver.log_path);
  stream_frames(**sink, kJoinAt, kLateFrames, origin);
  ASSERT_TRUE((*sink)->close().ok());
  receiver.process->wait(3000);  // then SIGINT: ffmpeg only gives up after 10 s without packets

  std::string dimensions;
  const int frames = decoded_frames(receiver, dimensions);
  std::printf("[ figures  ] late RTP receiver (joined at frame %d) decoded %d frames\n", kJoinAt,
              frames);
  // Keyframes every second (frames 30, 60, 90, 120): a receiver that joined
  // at 40 decodes at least one whole GOP, and nothing from before it joined.
  EXPECT_GE(frames, kFps) << testing::read_text(receiver.log_path);
  EXPECT_LE(frames, kLateFrames - kJoinAt);
}

}  // namespace
}  // namespace toonface::io
