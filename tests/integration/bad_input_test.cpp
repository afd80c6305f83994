// Bad input gets one clear error line and a non-zero exit, never a crash.
#include <gtest/gtest.h>

#include "tests/integration/helpers.hpp"
#include "tests/support/data_dir.hpp"

namespace toonface::testing {
namespace {

// Exactly one "toonface: ..." line naming `subject`, a normal exit with
// `expected_exit` (not a signal, not an abort).
void expect_one_line_error(const CommandResult& r, int expected_exit, const std::string& subject) {
  EXPECT_EQ(r.term_signal, 0) << "killed by signal " << r.term_signal << "\n" << r.err;
  EXPECT_EQ(r.exit_code, expected_exit) << r.err;
  const auto errors = error_lines(r.err);
  ASSERT_EQ(errors.size(), 1u) << r.err;
  EXPECT_NE(errors[0].find(subject), std::string::npos) << errors[0];
}

// The first 40% of `clip`'s bytes, as a recording cut off by a full disk.
std::string truncated_copy(const std::string& clip, const TempDir& dir) {
  const auto cut = dir / "video14-cut.wmv";
  const std::string bytes = read_file(clip);
  std::ofstream(cut, std::ios::binary)
      .write(bytes.data(), static_cast<long>(bytes.size() * 4 / 10));
  return cut;
}

TEST(BadInput, MissingInputFile) {
  TempDir dir;
  const auto missing = dir / "no-such-clip.wmv";
  const auto r =
      run(toonface_exe() + " replay " + missing + " --output " + (dir / "o.mp4"), dir.path());
  expect_one_line_error(r, 1, missing);
}

TEST(BadInput, TruncatedClip) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/video14.wmv");
  TempDir dir;
  const std::string cut = truncated_copy(clip, dir);
  const auto r =
      run(toonface_exe() + " replay " + cut + " --output " + (dir / "o.mp4"), dir.path());
  expect_one_line_error(r, 1, cut);
}

// The bench used to print the timings of the frames before the damage and
// exit 0, as if the clip were whole.
TEST(BadInput, TruncatedClipFailsTheBench) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/video14.wmv");
  TempDir dir;
  const std::string cut = truncated_copy(clip, dir);
  const auto r = run(toonface_exe() + " bench --cores 1 " + cut, dir.path());
  expect_one_line_error(r, 1, cut);
}

TEST(BadInput, GarbageFile) {
  TempDir dir;
  const auto junk = dir / "junk.mp4";
  std::ofstream(junk) << std::string(5000, 'x');
  const auto r =
      run(toonface_exe() + " replay " + junk + " --output " + (dir / "o.mp4"), dir.path());
  expect_one_line_error(r, 1, junk);
}

// A mistake on the command line is a usage error and names the flag.
TEST(BadInput, UnknownOutputSchemeIsAUsageErrorNamingTheFlag) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/video14.wmv");
  TempDir dir;
  const auto r =
      run(toonface_exe() + " replay " + shell_quote(clip) + " --output ftp://host/x", dir.path());
  expect_one_line_error(r, 2, "--output ftp://host/x: unknown output scheme");
}

TEST(BadInput, UnknownOutputSchemeInAConfigNamesTheKey) {
  TempDir dir;
  const auto config = dir / "ftp.toml";
  std::ofstream(config) << "[output]\ntargets = [\"ftp://host/x\"]\n";
  const auto r = run(toonface_exe() + " run --config " + config, dir.path());
  expect_one_line_error(r, 2, config + ": output.targets: ftp://host/x");
}

TEST(BadInput, V4l2OutputThatIsNotACharacterDeviceIsRefusedAndNotCreated) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/video14.wmv");
  TempDir dir;
  const auto fake_device = dir / "video42";
  const auto r =
      run(toonface_exe() + " replay " + shell_quote(clip) + " --output v4l2:" + fake_device,
          dir.path());
  expect_one_line_error(r, 1, fake_device);
  EXPECT_FALSE(std::filesystem::exists(fake_device));
}

TEST(BadInput, RtpWithoutSdpIsAUsageError) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/video14.wmv");
  TempDir dir;
  const auto r =
      run(toonface_exe() + " replay " + shell_quote(clip) + " --output rtp://127.0.0.1:25010",
          dir.path());
  expect_one_line_error(r, 2, "--sdp");
  EXPECT_EQ(error_lines(r.err)[0].find("output.sdp"), std::string::npos) << r.err;
}

TEST(BadInput, SdpWithoutAnRtpOutputIsAUsageError) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/video14.wmv");
  TempDir dir;
  const auto r = run(toonface_exe() + " replay " + shell_quote(clip) + " --output " +
                         (dir / "o.mp4") + " --sdp " + (dir / "s.sdp"),
                     dir.path());
  expect_one_line_error(r, 2, "--sdp " + (dir / "s.sdp"));
  EXPECT_FALSE(std::filesystem::exists(dir / "o.mp4"));
}

TEST(BadInput, BrokenConfig) {
  TempDir dir;
  const auto config = dir / "broken.toml";
  std::ofstream(config) << "[output]\nfps = \"fast\"\n";
  const auto r = run(toonface_exe() + " run --config " + config, dir.path());
  expect_one_line_error(r, 2, config + ": output.fps");
}

TEST(BadInput, ConfigWithSyntaxError) {
  TempDir dir;
  const auto config = dir / "syntax.toml";
  std::ofstream(config) << "[input\nsource = 3\n";
  const auto r = run(toonface_exe() + " run --config " + config, dir.path());
  expect_one_line_error(r, 2, config + ":1");
}

// Nothing but toonface's own line: no OpenCV warning beside it.
TEST(BadInput, UnreadableImageInTrackImage) {
  TempDir dir;
  const auto r = run(toonface_exe() + " track-image " + (dir / "none.png"), dir.path());
  expect_one_line_error(r, 1, "none.png: cannot open the image");
  EXPECT_EQ(lines_of(r.err).size(), 1u) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

// Each bad image gets its line; the good ones are still tracked.
TEST(BadInput, TrackImageGoesOnAfterBadImages) {
  TOONFACE_REQUIRE_DATA(face, "landmarks/afw/1051618982_1.jpg");
  TempDir dir;
  const auto junk = dir / "junk.jpg";
  std::ofstream(junk) << std::string(300, 'x');
  const auto r = run(
      toonface_exe() + " track-image " + (dir / "none.png") + " " + junk + " " + shell_quote(face),
      dir.path());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const auto errors = error_lines(r.err);
  ASSERT_EQ(errors.size(), 2u) << r.err;
  EXPECT_NE(errors[0].find("none.png"), std::string::npos) << errors[0];
  EXPECT_NE(errors[1].find("junk.jpg: not an image"), std::string::npos) << errors[1];
  EXPECT_EQ(lines_of(r.err).size(), 2u) << r.err;
  const auto out = lines_of(r.out);
  ASSERT_EQ(out.size(), 1u) << r.out;
  const auto j = nlohmann::json::parse(out[0]);
  EXPECT_EQ(j.at("file").get<std::string>(), face);
  EXPECT_FALSE(j.at("faces").empty());
}

// OpenCV used to abort the process (exit 134) on a name it has no writer for.
TEST(BadInput, RenderOutWithoutAnImageExtension) {
  TempDir dir;
  for (const char* name : {"x", "x.nope"}) {
    const auto r = run(toonface_exe() + " render --out " + (dir / name), dir.path());
    expect_one_line_error(r, 2, "--out " + (dir / name) + ": no image format");
    EXPECT_FALSE(std::filesystem::exists(dir / name));
  }
  const auto r = run(toonface_exe() + " render --sheet " + (dir / "sheet"), dir.path());
  expect_one_line_error(r, 2, "--sheet " + (dir / "sheet") + ": no image format");
}

TEST(BadInput, RenderOutInAMissingFolder) {
  TempDir dir;
  const auto path = dir / "no-such-folder/x.png";
  const auto r = run(toonface_exe() + " render --out " + path, dir.path());
  expect_one_line_error(r, 1, path + ": cannot write the image");
}

// The kid rig draws yaw within +-45 degrees: 60 is refused, with that range.
TEST(BadInput, RenderParamOutsideTheRigsRange) {
  TempDir dir;
  const auto r = run(toonface_exe() + " render -p yaw=60 --out " + (dir / "x.png"), dir.path());
  expect_one_line_error(r, 2, "'yaw': 60 is outside -45..45 degrees");
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
  const auto cat =
      run(toonface_exe() + " render --rig cat -p pitch=-31 --out " + (dir / "y.png"), dir.path());
  expect_one_line_error(cat, 2, "'pitch': -31 is outside -30..30 degrees");
}

// A rig file's short key is not a parameter name; the answer says which is.
TEST(BadInput, RenderParamByTheRigFilesKey) {
  TempDir dir;
  const auto r =
      run(toonface_exe() + " render -p eye_open_l=0.5 --out " + (dir / "x.png"), dir.path());
  expect_one_line_error(r, 2, "the parameter is eye_open_left");
}

// CLI11's own errors are one line too, naming the flag.
TEST(BadInput, FlagErrorsAreOneLineNamingTheFlag) {
  TempDir dir;
  const auto r = run(toonface_exe() + " replay x.wmv --output o.mp4 --fps 500", dir.path());
  expect_one_line_error(r, 2, "--fps");
  EXPECT_EQ(lines_of(r.err).size(), 1u) << r.err;
  const auto unknown = run(toonface_exe() + " render --wobble 3", dir.path(), "unknown");
  expect_one_line_error(unknown, 2, "--wobble");
  EXPECT_EQ(lines_of(unknown.err).size(), 1u) << unknown.err;
}

TEST(BadInput, BadRenderParameter) {
  TempDir dir;
  const auto r =
      run(toonface_exe() + " render --param wobble=3 --out " + (dir / "x.png"), dir.path());
  expect_one_line_error(r, 2, "wobble");
}

}  // namespace
}  // namespace toonface::testing
