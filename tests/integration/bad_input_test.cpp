// Bad input gets one clear error line and a non-zero exit, never a crash.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <regex>
#include <tuple>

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

// --- Issue 15: bad input that crashed, hung or ran away ---------------------

// ffmpeg's test pattern, `frames` frames at `size` and 10 fps.
std::string make_clip(const TempDir& dir, const std::string& name, const std::string& size,
                      int frames, const std::string& codec_args) {
  const std::string path = dir / name;
  const auto r =
      run("ffmpeg -nostdin -hide_banner -loglevel error -y -f lavfi -i testsrc=size=" + size +
              ":rate=10 -frames:v " + std::to_string(frames) + " " + codec_args + " " +
              shell_quote(path),
          dir.path(), "ffmpeg");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return path;
}

std::vector<std::string> toml_crash_inputs() {
  std::vector<std::string> files;
  for (const auto& entry :
       std::filesystem::directory_iterator(source_dir() / "fuzz/crashes/config"))
    if (entry.path().filename().string().starts_with("toml-"))
      files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

// "free(): invalid next size" (libswscale wrote past a 2x2 frame's buffer).
TEST(BadInput, TinyFramesAreRefusedByReplayAndTrackVideo) {
  TempDir dir;
  for (const char* size : {"2x2", "4x4", "12x12"}) {
    const std::string clip = make_clip(dir, std::string("tiny-") + size + ".mkv", size, 10,
                                       "-c:v ffv1 -pix_fmt yuv420p");
    const auto replay =
        run(toonface_exe() + " replay " + clip + " --output " + (dir / "o.mp4"), dir.path());
    expect_one_line_error(replay, 1, clip + ": frame size " + size + " is below 16x16");
    const auto track = run(toonface_exe() + " track-video " + clip, dir.path());
    expect_one_line_error(track, 1, clip + ": frame size " + size + " is below 16x16");
  }
}

// A 16000x16000 file took 3.98 GB and 78 s before it failed.
TEST(BadInput, HugeFramesAreRefusedAtOnceWithoutTheMemory) {
  TempDir dir;
  const std::string huge = dir / "huge.y4m";
  std::ofstream(huge, std::ios::binary) << "YUV4MPEG2 W16000 H16000 F30:1 Ip A1:1 C420jpeg\nFRAME\n"
                                        << std::string(2000, '\x80');
  for (const std::string& command :
       {" replay " + huge + " --output " + (dir / "o.mp4"), " track-video " + huge}) {
    const auto start = std::chrono::steady_clock::now();
    const auto r = run(toonface_exe() + command, dir.path(), "huge", std::chrono::seconds(60));
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    expect_one_line_error(r, 1, huge + ": frame size 16000x16000 is beyond 8192x4320");
    EXPECT_LT(s, 15.0) << command;
    EXPECT_LT(r.max_rss_kb, 1'000'000) << command;
  }
}

// One pts flipped to 9300 s made replay render 30 fps up to it (41 MB in
// 60 s): the output is as long as the clip's 30 frames at 10 fps.
TEST(BadInput, OneTimestampFarAheadDoesNotStretchTheReplay) {
  TempDir dir;
  const std::string clip =
      make_clip(dir, "flip.mkv", "64x48", 30,
                "-c:v mpeg4 -bsf:v 'setts=pts=if(eq(N\\,5)\\,PTS+9300000\\,PTS)'");
  const auto r =
      run(toonface_exe() + " replay " + clip + " --size 160x120 --output " + (dir / "o.mp4"),
          dir.path(), "replay", std::chrono::seconds(120));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto p = probe(dir / "o.mp4", dir.path());
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->duration_s, 3.0, 0.4);
  EXPECT_NEAR(static_cast<double>(p->frames), 90.0, 12.0);
}

// The moov promises 20 frames over 2 s; the mdat holds none. Both commands
// exited 0 (replay's check skipped a run without frames).
TEST(BadInput, AFileWithoutFramesFailsReplayAndTrackVideo) {
  TempDir dir;
  const std::string whole =
      make_clip(dir, "whole.mp4", "64x48", 20, "-c:v mjpeg -movflags +faststart");
  const std::string bytes = read_file(whole);
  const std::string empty = dir / "noframes.mp4";
  std::ofstream(empty, std::ios::binary) << bytes.substr(0, bytes.find("mdat") + 4);
  const auto replay =
      run(toonface_exe() + " replay " + empty + " --output " + (dir / "o.mp4"), dir.path());
  expect_one_line_error(replay, 1, empty + ": no video frames (its header announces 2.00 s)");
  const auto track = run(toonface_exe() + " track-video " + empty, dir.path());
  expect_one_line_error(track, 1, empty + ": no video frames (its header announces 2.00 s)");
  EXPECT_TRUE(track.out.empty()) << track.out;
}

// A file cut in half that FFmpeg reads to a "clean" end: replay refused it,
// track-video printed its frames and exited 0. One check, in the source,
// for both.
TEST(BadInput, ACutFileFailsReplayAndTrackVideo) {
  TempDir dir;
  const std::string whole = make_clip(dir, "whole.mkv", "64x48", 50, "-c:v mpeg4");
  const std::string bytes = read_file(whole);
  const std::string cut = dir / "cut.mkv";
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  const auto track = run(toonface_exe() + " track-video " + cut, dir.path());
  expect_one_line_error(track, 1, cut + ": stream ends at ");
  EXPECT_FALSE(track.out.empty());  // the frames before the cut are still tracked
  const auto replay =
      run(toonface_exe() + " replay " + cut + " --output " + (dir / "o.mp4"), dir.path());
  expect_one_line_error(replay, 1, cut + ": stream ends at ");
}

// Each used to block in open() until a writer came, or never end.
TEST(BadInput, AFifoOrADeviceAsInputIsRefusedAtOnce) {
  TempDir dir;
  const std::string fifo = dir / "clip.mp4";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const auto replay = run(toonface_exe() + " replay " + fifo + " --output " + (dir / "o.mp4"),
                          dir.path(), "fifo", std::chrono::seconds(30));
  expect_one_line_error(replay, 1, fifo + ": is a FIFO, not a video file");
  const auto track =
      run(toonface_exe() + " track-video /dev/zero", dir.path(), "zero", std::chrono::seconds(30));
  expect_one_line_error(track, 1, "/dev/zero: is a character device, not a video file");
}

TEST(BadInput, AConfigThatIsAFifoADeviceOrAFolderIsRefusedAtOnce) {
  TempDir dir;
  const std::string fifo = dir / "fifo.toml";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  for (const auto& [config, problem] :
       std::vector<std::pair<std::string, std::string>>{{fifo, "is a FIFO"},
                                                        {"/dev/zero", "is a character device"},
                                                        {dir.path().string(), "is a folder"}}) {
    for (const char* command : {" run --config ", " track-video x.mp4 --config "}) {
      const auto r =
          run(toonface_exe() + command + config, dir.path(), "config", std::chrono::seconds(30));
      expect_one_line_error(r, 2, config + ": the config file " + problem + ", not a regular file");
    }
  }
}

TEST(BadInput, ARigThatIsADeviceOrAFifoIsRefusedAtOnce) {
  TempDir dir;
  const std::string fifo = dir / "rig.json";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  for (const auto& [rig, kind] : std::vector<std::pair<std::string, std::string>>{
           {"/dev/zero", "a character device"}, {fifo, "a FIFO"}}) {
    const auto r = run(toonface_exe() + " render --rig " + rig + " --out " + (dir / "x.png"),
                       dir.path(), "rig", std::chrono::seconds(30));
    expect_one_line_error(r, 1, rig + ": the rig file is " + kind + ", not a regular file");
    const std::string config = dir / "rig.toml";
    std::ofstream(config) << "[avatar]\nrig = \"" << rig << "\"\n";
    const auto loaded = run(toonface_exe() + " run --config " + config, dir.path(), "rigconfig",
                            std::chrono::seconds(30));
    expect_one_line_error(loaded, 2, config + ": avatar.rig: " + rig + ": the rig file is " + kind);
  }
}

// A rig whose fill is an empty object reached nlohmann's const operator[]
// of a missing key: undefined behaviour in a release build.
TEST(BadInput, ARigWithAnEmptyFillObject) {
  TempDir dir;
  const std::string rig = dir / "fill.json";
  std::ofstream(rig) << R"({"format": "toonface-rig", "version": 1, "parts": [{"name": "disc",
      "shape": {"ellipse": {"radii": [0.2, 0.2]}}, "fill": {}}]})";
  const auto r =
      run(toonface_exe() + " render --rig " + rig + " --out " + (dir / "x.png"), dir.path());
  expect_one_line_error(r, 1, rig + ": part 'disc': fill: missing 'linear'");
}

// A smile model whose libsvm text claims 1e9 support vectors was a SIGSEGV;
// an emotion model nested 100000 deep overflowed the stack.
TEST(BadInput, DamagedModelFilesAreOneLineNotACrash) {
  TempDir dir;
  std::ifstream in(source_dir() / "models/smile_svm.json");
  nlohmann::json smile = nlohmann::json::parse(in);
  const std::string text = smile.at("libsvm_model").get<std::string>();
  smile["libsvm_model"] =
      std::regex_replace(text, std::regex("total_sv \\d+"), "total_sv 1000000000");
  const std::string bad_smile = dir / "smile.json";
  std::ofstream(bad_smile) << smile.dump();
  const std::string deep = dir / "emotion.json";
  std::ofstream(deep) << std::string(100000, '[') << std::string(100000, ']');
  for (const auto& [key, file, problem] :
       std::vector<std::tuple<std::string, std::string, std::string>>{
           {"smile_model", bad_smile,
            ": the embedded libsvm model: line 4: total_sv: 1000000000, expected 1..1000000"},
           {"emotion_model", deep, ": JSON nested deeper than 64 levels"}}) {
    const std::string config = dir / (key + ".toml");
    std::ofstream(config) << "[tracker]\n" << key << " = \"" << file << "\"\n";
    const auto r =
        run(toonface_exe() + " track-image --config " + config + " " + (dir / "none.png"),
            dir.path(), key);
    expect_one_line_error(r, 1, file + problem);
  }
}

// background = [4294967344, ...] rendered as 48; a bad target was found
// only when the pipeline was built. Both: exit 2 naming the file and key.
TEST(BadInput, ConfigValuesAreCheckedAtLoad) {
  TempDir dir;
  for (const auto& [toml, key] : std::vector<std::pair<std::string, std::string>>{
           {"[avatar]\nbackground = [4294967344, 0, 0, 255]\n",
            "avatar.background: components must be 0..255"},
           {"[output]\ntargets = [\"\"]\n", "output.targets: empty output URL"},
           {"[output]\ntargets = [\"a.mp4\", \"a.mp4\"]\n", "output.targets: "}}) {
    const std::string config = dir / "values.toml";
    std::ofstream(config) << toml;
    const auto r = run(toonface_exe() + " run --config " + config, dir.path());
    expect_one_line_error(r, 2, config + ": " + key);
  }
}

// Each input that crashed toml++ (fuzz/crashes/config/toml-*): one line
// naming the file, exit 2, for every command that reads a config.
TEST(BadInput, TomlCrashInputsAreOneLineAndExit2) {
  TempDir dir;
  const auto files = toml_crash_inputs();
  ASSERT_GE(files.size(), 8u);
  for (const std::string& file : files) {
    const auto r = run(toonface_exe() + " run --config " + shell_quote(file), dir.path());
    expect_one_line_error(r, 2, file + ":");
    EXPECT_EQ(r.err.find("Error while parsing"), std::string::npos) << r.err;  // toml++'s words
    const auto replay = run(toonface_exe() + " replay x.mp4 --output " + (dir / "o.mp4") +
                                " --config " + shell_quote(file),
                            dir.path(), "replay");
    expect_one_line_error(replay, 2, file + ":");
  }
}

}  // namespace
}  // namespace toonface::testing
