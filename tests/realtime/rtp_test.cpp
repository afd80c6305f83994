// Real-time runs: paced like a camera, so they run one at a time (RUN_SERIAL)
// and CPU contention from other tests cannot starve them.
#include <gtest/gtest.h>

#include "tests/integration/helpers.hpp"
#include "tests/support/data_dir.hpp"

namespace toonface::testing {
namespace {

TEST(Replay, RtpStreamIsDecodedByARealFfmpegStartedAtTheSameTime) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/video14.wmv");
  TempDir dir;
  const auto sdp = dir / "stream.sdp";
  const auto mp4 = dir / "avatar.mp4";
  // Paced like a camera, so the stream lasts the clip's 11.4 s.
  Process sender(toonface_exe() + " replay " + shell_quote(clip) +
                     " --realtime --output rtp://127.0.0.1:25004 --sdp " + sdp + " --output " + mp4,
                 dir.path(), "sender");
  ASSERT_TRUE(wait_for_file(sdp, std::chrono::seconds(30))) << sender.err_so_far();
  const std::string sdp_text = read_file(sdp);
  EXPECT_NE(sdp_text.find("sprop-parameter-sets="), std::string::npos) << sdp_text;
  EXPECT_NE(sdp_text.find("H264/90000"), std::string::npos) << sdp_text;
  Process receiver("ffmpeg -nostdin -loglevel error -protocol_whitelist file,udp,rtp -i " + sdp +
                       " -f framecrc " + (dir / "received.crc"),
                   dir.path(), "receiver");
  const auto sent = sender.wait(std::chrono::seconds(60));
  ASSERT_EQ(sent.exit_code, 0) << sent.err;
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  receiver.signal(SIGINT);  // ffmpeg finishes its output on SIGINT
  receiver.wait(std::chrono::seconds(20));
  int decoded = 0;
  for (const auto& line : lines_of(read_file(dir / "received.crc")))
    if (!line.empty() && line[0] != '#') ++decoded;
  // What was sent: the same frames went to the mp4.
  const auto p = probe(mp4, dir.path());
  ASSERT_TRUE(p.has_value());
  // 11.4 s of 30 fps ticks; the mp4 holds every frame rendered.
  const auto counts = render_counts(sent.err);
  ASSERT_TRUE(counts.has_value()) << sent.err;
  EXPECT_NEAR(static_cast<double>(counts->ticks()), 342, 6) << sent.err;
  EXPECT_EQ(p->frames, counts->rendered) << sent.err;
  EXPECT_GE(decoded, static_cast<int>(0.9 * static_cast<double>(p->frames)))
      << "ffmpeg decoded " << decoded << " of " << p->frames << " frames";
}

}  // namespace
}  // namespace toonface::testing
