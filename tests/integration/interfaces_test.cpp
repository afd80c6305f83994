// What the commands print and take: the tracking JSON's fields, --config on
// every command that tracks, the log's form under journald, --help's
// defaults, eval's lines.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <string>

#include "tests/integration/helpers.hpp"
#include "tests/support/data_dir.hpp"

namespace toonface::testing {
namespace {

std::set<std::string> keys_of(const nlohmann::json& object) {
  std::set<std::string> keys;
  for (const auto& [key, value] : object.items()) keys.insert(key);
  return keys;
}

// The fields README's "Tracking JSON" lists, and no others.
const std::set<std::string> kFaceKeys = {"box_px", "confidence", "landmarks_px", "pose_deg",
                                         "expression"};
const std::set<std::string> kExpressionKeys = {
    "smile",           "eye_open_left",    "eye_open_right", "mouth_open",  "mouth_wide",
    "brow_raise_left", "brow_raise_right", "blink_left",     "blink_right", "emotions"};
const std::set<std::string> kEmotionKeys = {"anger", "disgust", "fear",
                                            "joy",   "sadness", "surprise"};

TEST(Interfaces, TrackImageJsonHasExactlyTheReadmeFieldsWithConfidence) {
  TOONFACE_REQUIRE_DATA(face, "landmarks/afw/1051618982_1.jpg");
  TempDir dir;
  const auto r = run(toonface_exe() + " track-image " + shell_quote(face), dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(keys_of(j), (std::set<std::string>{"file", "faces"}));
  ASSERT_FALSE(j.at("faces").empty());
  const auto& f = j["faces"][0];
  EXPECT_EQ(keys_of(f), kFaceKeys);
  EXPECT_EQ(keys_of(f.at("expression")), kExpressionKeys);
  EXPECT_EQ(keys_of(f["expression"].at("emotions")), kEmotionKeys);
  const double confidence = f.at("confidence").get<double>();
  EXPECT_GT(confidence, 0.3) << "a kept face passed min_confidence";
  EXPECT_LE(confidence, 1.0);
}

TEST(Interfaces, TrackVideoJsonHasExactlyTheReadmeFields) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/change_lighting.wmv");
  TempDir dir;
  const auto r = run(toonface_exe() + " track-video " + shell_quote(clip), dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int tracked = 0;
  for (const auto& line : lines_of(r.out)) {
    const auto j = nlohmann::json::parse(line);
    std::set<std::string> expected = {"frame", "t_ms", "tracked", "confidence"};
    if (j.at("tracked").get<bool>()) {
      ++tracked;
      expected.insert(kFaceKeys.begin(), kFaceKeys.end());
      EXPECT_GT(j.at("confidence").get<double>(), 0.0) << line;
    } else {
      EXPECT_EQ(j.at("confidence").get<double>(), 0.0) << line;
    }
    EXPECT_EQ(keys_of(j), expected) << line;
  }
  EXPECT_GT(tracked, 0);
}

std::string write_config(const TempDir& dir, const std::string& name, const std::string& text) {
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path;
}

// Every yaw and pitch the tracking JSON `out` holds.
std::vector<double> angles_of(const std::string& out) {
  std::vector<double> angles;
  auto add = [&](const nlohmann::json& pose) {
    angles.push_back(pose.at("yaw").get<double>());
    angles.push_back(pose.at("pitch").get<double>());
  };
  for (const auto& line : lines_of(out)) {
    const auto j = nlohmann::json::parse(line);
    if (j.value("tracked", false)) add(j["pose_deg"]);
    if (j.contains("faces"))
      for (const auto& f : j["faces"]) add(f["pose_deg"]);
  }
  return angles;
}

// The two estimators differ by several degrees on a turned head
// (docs/pose.md), so the config must reach the tracker.
TEST(Interfaces, TrackVideoAndTrackImageTakeTheConfigsPoseEstimator) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/change_lighting.wmv");
  TOONFACE_REQUIRE_DATA(face, "landmarks/afw/1051618982_1.jpg");
  TempDir dir;
  const auto pnp = write_config(dir, "pnp.toml", "[tracker]\npose_estimator = \"pnp\"\n");
  const auto geometric =
      write_config(dir, "geometric.toml", "[tracker]\npose_estimator = \"geometric\"\n");
  for (const std::string& command :
       {"track-video " + shell_quote(clip), "track-image " + shell_quote(face)}) {
    const auto a = run(toonface_exe() + " " + command + " --config " + pnp, dir.path(), "pnp");
    const auto b =
        run(toonface_exe() + " " + command + " --config " + geometric, dir.path(), "geometric");
    const auto c = run(toonface_exe() + " " + command, dir.path(), "default");
    ASSERT_EQ(a.exit_code, 0) << command << "\n" << a.err;
    ASSERT_EQ(b.exit_code, 0) << command << "\n" << b.err;
    ASSERT_EQ(c.exit_code, 0) << command << "\n" << c.err;
    const auto ya = angles_of(a.out), yb = angles_of(b.out);
    ASSERT_EQ(ya.size(), yb.size()) << command;
    ASSERT_FALSE(ya.empty()) << command;
    double largest = 0;
    for (std::size_t i = 0; i < ya.size(); ++i)
      largest = std::max(largest, std::abs(ya[i] - yb[i]));
    EXPECT_GT(largest, 1.0) << command << ": pnp and geometric give the same pose";
    EXPECT_EQ(a.out, c.out) << command << ": pnp is the default";
  }
}

TEST(Interfaces, TrackingCommandsRefuseABrokenConfig) {
  TempDir dir;
  const auto broken = write_config(dir, "broken.toml", "[tracker]\npose_estimator = \"guess\"\n");
  for (const char* command : {"track-video x.wmv", "track-image x.png"}) {
    const auto r = run(toonface_exe() + " " + command + " --config " + broken, dir.path());
    EXPECT_EQ(r.exit_code, 2) << command << "\n" << r.err;
    const auto errors = error_lines(r.err);
    ASSERT_EQ(errors.size(), 1u) << r.err;
    EXPECT_NE(errors[0].find(broken + ": tracker.pose_estimator"), std::string::npos) << errors[0];
  }
}

// --config's [output] size and rate are the replay's, unless --size/--fps say otherwise.
TEST(Interfaces, ReplayTakesTheConfigsOutputSizeAndRate) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/change_lighting.wmv");
  TempDir dir;
  const auto config =
      write_config(dir, "small.toml", "[output]\nwidth = 320\nheight = 240\nfps = 25\n");
  const auto out = dir / "a.mkv";
  const auto r = run(
      toonface_exe() + " replay " + shell_quote(clip) + " --config " + config + " --output " + out,
      dir.path(), "replay");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto p = probe(out, dir.path());
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->width, 320);
  EXPECT_EQ(p->height, 240);
  EXPECT_NEAR(p->fps, 25.0, 1e-6);

  const auto out2 = dir / "b.mkv";
  const auto r2 = run(toonface_exe() + " replay " + shell_quote(clip) + " --config " + config +
                          " --size 160x120 --fps 20 --output " + out2,
                      dir.path(), "replay2");
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  const auto p2 = probe(out2, dir.path());
  ASSERT_TRUE(p2.has_value());
  EXPECT_EQ(p2->width, 160);
  EXPECT_EQ(p2->height, 120);
  EXPECT_NEAR(p2->fps, 20.0, 1e-6);
}

// Under journald (JOURNAL_STREAM names stderr) every line, the command's own
// "toonface: ..." line included, starts with its syslog priority; with a
// JOURNAL_STREAM that is not stderr's (inherited, then redirected), lines
// are for a person.
TEST(Interfaces, JournaldPriorityOnlyWhenJournalStreamIsStderr) {
  TempDir dir;
  const std::string journal = journal_stream_for(dir.path(), "journal");
  const auto failed =
      run("env JOURNAL_STREAM=" + journal + " " + toonface_exe() + " render --out " + (dir / "x"),
          dir.path(), "journal");
  EXPECT_EQ(failed.exit_code, 2);
  ASSERT_EQ(lines_of(failed.err).size(), 1u) << failed.err;
  EXPECT_EQ(lines_of(failed.err)[0].rfind("<3>toonface: --out ", 0), 0u) << failed.err;

  const auto rendered = run("env JOURNAL_STREAM=" + journal_stream_for(dir.path(), "journal-ok") +
                                " " + toonface_exe() + " render --out " + (dir / "y.png"),
                            dir.path(), "journal-ok");
  EXPECT_EQ(rendered.exit_code, 0) << rendered.err;
  ASSERT_FALSE(lines_of(rendered.err).empty());
  for (const auto& line : lines_of(rendered.err)) EXPECT_EQ(line.rfind("<6>", 0), 0u) << line;

  const auto elsewhere =
      run("env JOURNAL_STREAM=" + journal + " " + toonface_exe() + " render --out " + (dir / "x"),
          dir.path(), "terminal");
  EXPECT_EQ(elsewhere.exit_code, 2);
  ASSERT_EQ(lines_of(elsewhere.err).size(), 1u) << elsewhere.err;
  EXPECT_EQ(lines_of(elsewhere.err)[0].rfind("toonface: --out ", 0), 0u) << elsewhere.err;
}

// render used to log to stdout, in spdlog's default form.
TEST(Interfaces, RenderLogsToStderrLikeEveryCommand) {
  TempDir dir;
  const auto r = run(toonface_exe() + " render --out " + (dir / "y.png"), dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  const std::regex log_line(R"(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d{3} info: .*)");
  ASSERT_FALSE(lines_of(r.err).empty());
  for (const auto& line : lines_of(r.err)) EXPECT_TRUE(std::regex_match(line, log_line)) << line;
}

TEST(Interfaces, HelpShowsTheDefaults) {
  TempDir dir;
  const auto replay = run(toonface_exe() + " replay --help", dir.path(), "replay");
  EXPECT_EQ(replay.exit_code, 0);
  EXPECT_TRUE(std::regex_search(replay.out, std::regex(R"(--fps[^\n]*=30\b)"))) << replay.out;
  EXPECT_TRUE(std::regex_search(replay.out, std::regex(R"(--size[^\n]*=640x480)"))) << replay.out;
  const auto render = run(toonface_exe() + " render --help", dir.path(), "render");
  EXPECT_TRUE(std::regex_search(render.out, std::regex(R"(--rig[^\n]*=kid)"))) << render.out;
  EXPECT_TRUE(std::regex_search(render.out, std::regex(R"(--size[^\n]*=640x480)"))) << render.out;
  const auto eval = run(toonface_exe() + " eval --help", dir.path(), "eval");
  EXPECT_TRUE(std::regex_search(eval.out, std::regex(R"(--afw-every[^\n]*=1\b)"))) << eval.out;
  const auto top = run(toonface_exe() + " --help", dir.path(), "top");
  EXPECT_NE(top.out.find("TOONFACE_MODELS"), std::string::npos) << top.out;
  EXPECT_NE(top.out.find("TOONFACE_DATA"), std::string::npos) << top.out;
}

TEST(Interfaces, EvalExpressionHonoursToonfaceData) {
  TempDir dir;
  const auto missing = dir / "no-data";
  const auto r =
      run("env TOONFACE_DATA=" + missing + " " + toonface_exe() + " eval-expression", dir.path());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const auto errors = error_lines(r.err);
  ASSERT_EQ(errors.size(), 1u) << r.err;
  EXPECT_NE(errors[0].find(missing), std::string::npos) << errors[0];
}

// It promised blink figures and printed none: one line per listed clip,
// scored as tests/tracker/blink_test.cpp scores them (`--only blinks`: the
// whole command takes minutes, and prints nothing else then).
TEST(Interfaces, EvalExpressionPrintsTheBlinkFigures) {
  TempDir dir;
  const auto r = run(toonface_exe() + " eval-expression --only blinks", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.find("smile"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("channels"), std::string::npos) << r.out;
  for (const char* clip :
       {"video14.wmv \\(171 frames\\): \\d of 2", "default.wmv \\(288 frames\\): \\d of 6"})
    EXPECT_TRUE(
        std::regex_search(r.out, std::regex(std::string("blinks video/webcam/") + clip +
                                            " found within \\+-1 frame[^\\n]*, \\d+ false alarm")))
        << clip << "\n"
        << r.out;
}

// Measure 1 is coverage, measure 2 accuracy: each prints its own lines.
TEST(Interfaces, EvalMeasuresOneAndTwoPrintTheirOwnLines) {
  TempDir dir;
  const auto one = run(toonface_exe() + " eval -m 1 --afw-every 100", dir.path(), "one");
  const auto two = run(toonface_exe() + " eval -m 2 --afw-every 100", dir.path(), "two");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_NE(one.out, two.out);
  int ones = 0, twos = 0;
  for (const auto& line : lines_of(one.out)) {
    EXPECT_EQ(line.rfind("[2]", 0), std::string::npos) << line;
    ones += line.rfind("[1]", 0) == 0;
  }
  for (const auto& line : lines_of(two.out)) {
    EXPECT_EQ(line.rfind("[1]", 0), std::string::npos) << line;
    twos += line.rfind("[2]", 0) == 0;
  }
  EXPECT_EQ(ones, 2) << one.out;  // AFW, Menpo
  EXPECT_EQ(twos, 4) << two.out;
}

// docs/pose.md quotes `toonface eval -m 4`: the figure and the frames it is
// over must be the command's.
TEST(Interfaces, PoseDocQuotesEvalsYawCorrelation) {
  TempDir dir;
  const auto r = run(toonface_exe() + " eval -m 4", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::smatch printed;
  ASSERT_TRUE(std::regex_search(
      r.out, printed,
      std::regex(
          R"(\[4\] yaw vs CLM Ry on video14[^:]*: ([0-9.]+), [^\n]* over the (\d+) tracked frames where CLM's success flag holds)")))
      << r.out;
  const std::string doc = read_file(source_dir() / "docs" / "pose.md");
  std::smatch quoted;
  ASSERT_TRUE(std::regex_search(
      doc, quoted,
      std::regex(
          R"(correlates with\s+the CLM-framework reference[^=]*r = ([0-9.]+) over the (\d+) frames)")))
      << "docs/pose.md no longer quotes the figure";
  EXPECT_EQ(quoted[1].str(), printed[1].str());
  EXPECT_EQ(quoted[2].str(), printed[2].str());
}

// log.level = "debug" adds what the tracker and the outputs did, not frames.
TEST(Interfaces, DebugLevelSaysWhatTheTrackerAndOutputsDid) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/change_lighting.wmv");
  TempDir dir;
  const auto config = write_config(dir, "debug.toml", "[log]\nlevel = \"debug\"\n");
  const auto r = run(toonface_exe() + " replay " + shell_quote(clip) + " --config " + config +
                         " --output " + (dir / "o.mkv"),
                     dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(
      std::regex_search(r.err, std::regex(R"(debug: face found at frame \d+: box \d+x\d+)")))
      << r.err;
  EXPECT_TRUE(std::regex_search(r.err, std::regex(R"(debug: tracker: pnp pose, faces from 40 px)")))
      << r.err;
  EXPECT_TRUE(
      std::regex_search(r.err, std::regex(R"(debug: output [^\n]*o\.mkv: 640x480 at 30 fps)")))
      << r.err;
  int debug_lines = 0;
  for (const auto& line : lines_of(r.err))
    debug_lines += line.find(" debug: ") != std::string::npos;
  EXPECT_LT(debug_lines, 20) << "debug lines per frame:\n" << r.err;
  const auto quiet =
      run(toonface_exe() + " replay " + shell_quote(clip) + " --output " + (dir / "p.mkv"),
          dir.path(), "quiet");
  EXPECT_EQ(quiet.err.find(" debug: "), std::string::npos) << quiet.err;
}

}  // namespace
}  // namespace toonface::testing
