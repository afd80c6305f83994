// The config loader on text and files that crashed or hung it: built from
// daemon/config.cpp and daemon/toml_guard.cpp alone, so scripts/test.sh runs
// it under AddressSanitizer and UBSan too.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "daemon/config.hpp"
#include "daemon/toml_guard.hpp"
#include "tests/support/process.hpp"

namespace toonface::daemon {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

// The saved fuzzer findings of the config target that crashed toml++
// (fuzz/README.md, "Inputs that crashed toml++").
const fs::path kCrashDir = fs::path(TOONFACE_SOURCE_DIR) / "fuzz/crashes/config";

std::vector<fs::path> crash_inputs() {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(kCrashDir))
    if (entry.path().filename().string().starts_with("toml-")) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

// Each file is refused by the guard, with where and why, before toml++
// sees it (toml++'s own messages say "Error while parsing ...").
TEST(TomlCrashes, EveryCrashInputIsOneLineNamingTheFile) {
  const auto files = crash_inputs();
  ASSERT_GE(files.size(), 8u);
  for (const fs::path& file : files) {
    auto loaded = load_config(file.string());
    ASSERT_FALSE(loaded.ok()) << file;
    const std::string& message = loaded.error().message;
    EXPECT_EQ(message.rfind(file.string() + ":", 0), 0u) << message;
    // FILE:LINE:COLUMN: problem (no std::regex here: GCC 12 warns falsely on
    // it in the sanitizer build).
    const std::string where = message.substr(file.string().size() + 1);
    std::size_t line_end = 0, column_end = 0;
    EXPECT_GT(std::stoi(where, &line_end), 0) << message;
    EXPECT_GT(std::stoi(where.substr(line_end + 1), &column_end), 0) << message;
    EXPECT_EQ(where.substr(line_end + 1 + column_end, 2), ": ") << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_EQ(message.find("Error while parsing"), std::string::npos) << message;
  }
}

TEST(TomlCrashes, EachIsTheHazardItIsNamedFor) {
  auto problem_of = [&](const char* name) {
    const auto hazard = find_toml_hazard(testing::read_file(kCrashDir / name));
    return hazard ? std::to_string(hazard->line) + ":" + std::to_string(hazard->column) + " " +
                        hazard->problem
                  : std::string("none");
  };
  EXPECT_EQ(problem_of("toml-invalid-utf8-d1-8f"),
            "1:1 a non-ASCII character outside a string or comment");
  EXPECT_EQ(problem_of("toml-table-header-newline"), "1:1 a table header needs a name after '['");
  EXPECT_EQ(problem_of("toml-table-header-percent"), "1:1 a table header needs a name after '['");
  EXPECT_EQ(problem_of("toml-datetime-t-colon"),
            "1:13 a date-time needs a time (HH:MM:SS) after its 'T'");
  EXPECT_EQ(problem_of("toml-array-closed-by-brace"), "1:4 '}' closes a '['");
  EXPECT_EQ(problem_of("toml-quote-inside-a-bare-value"),
            "1:11 a non-ASCII character outside a string or comment");
  EXPECT_EQ(problem_of("toml-non-ascii-after-line-ending-backslash"),
            "2:1 a non-ASCII character right after a line-ending backslash");
  EXPECT_EQ(problem_of("toml-non-ascii-after-a-backslash"),
            "1:8 a non-ASCII character right after a backslash");
}

// What the guard lets through is every config a user writes: non-ASCII in
// strings and comments, multi-line strings and arrays, dates with times.
TEST(TomlGuard, ValidTomlPasses) {
  for (const char* text : {
           "# Grüße, 日本語 comments are fine\n[log]\nlevel = \"info\" # ✓\n",
           "[input]\nsource = \"vidéo/клип.mp4\"\n",
           "a = 'ℕ literal'\nb = \"\"\"\nmulti ☃\nline\"\"\"\nc = '''x''''\n",
           "a = [\n  [1, 2],\n  [3],\n]\n[[t]]\nb = { c = [1, {d = 2}] }\n",
           "when = 1979-05-27T07:32:00Z\nday = 1979-05-27\nat = 07:32:00\n",
           "\"quoted key\" = 1\n[ \"q\" . b ]\nx = 2\n",
           "s = \"escaped \\\" quote [ { ]\"\n",
       }) {
    const auto hazard = find_toml_hazard(text);
    EXPECT_FALSE(hazard.has_value())
        << text << "\n-> " << hazard->line << ":" << hazard->column << " " << hazard->problem;
  }
  const auto shipped =
      find_toml_hazard(testing::read_file(fs::path(TOONFACE_SOURCE_DIR) / "config/toonface.toml"));
  EXPECT_FALSE(shipped.has_value()) << shipped->problem;
}

TEST(TomlGuard, RefusesWhatTomlPlusPlusMustNotSee) {
  struct Case {
    std::string text;
    int line, column;
    std::string problem;
  };
  for (const Case& c : std::vector<Case>{
           {"a = 1\n\xc3\xa9 = 2\n", 2, 1, "a non-ASCII character outside a string or comment"},
           {"a = \"x\"\xe3\x80\x80\n", 1, 8, "a non-ASCII character outside a string or comment"},
           {"a = \"\xc3\x28\"\n", 1, 6, "invalid UTF-8"},
           {"# \xed\xa0\x80 surrogate\n", 1, 3, "invalid UTF-8"},
           {"a = 1\n[[  \n", 2, 1, "a table header needs a name after '['"},
           {"[", 1, 1, "a table header needs a name after '['"},
           {"x = 2000-01-01T", 1, 15, "a date-time needs a time (HH:MM:SS) after its 'T'"},
           {"x = [1, 2,\n}\n", 2, 1, "'}' closes a '['"},
           {"x = {a = [1}]}\n", 1, 12, "'}' closes a '['"},
           {"s = \"\"\"a \\  \n\n \xef\xb9\xbf\"\"\"\n", 3, 2,
            "a non-ASCII character right after a line-ending backslash"},
           {"s = \"a\\\xc3\xa9\"\n", 1, 8, "a non-ASCII character right after a backslash"},
           // Once looped for ever: a ',' where an array expects a value.
           {"O=[[[[[,^15..:\xc3\xa9", 1, 15, "a non-ASCII character outside a string or comment"},
       }) {
    const auto hazard = find_toml_hazard(c.text);
    ASSERT_TRUE(hazard.has_value()) << c.text;
    EXPECT_EQ(hazard->problem, c.problem) << c.text;
    EXPECT_EQ(hazard->line, c.line) << c.text;
    EXPECT_EQ(hazard->column, c.column) << c.text;
  }
}

// `background = [4294967344, ...]` rendered as 48: the integer wrapped.
TEST(ConfigValues, BackgroundComponentsThatWouldWrapAreRefused) {
  for (const char* value : {"[4294967344, 0, 0, 255]", "[0, -1, 0, 255]", "[0, 0, 256, 255]",
                            "[0, 0, 0, 9223372036854775807]"}) {
    auto loaded =
        parse_config(std::string("[avatar]\nbackground = ") + value + "\n", "bg.toml", ".");
    ASSERT_FALSE(loaded.ok()) << value;
    EXPECT_EQ(
        loaded.error().message.rfind("bg.toml: avatar.background: components must be 0..255", 0),
        0u)
        << loaded.error().message;
  }
  auto fine = parse_config("[avatar]\nbackground = [0, 128, 255, 255]\n", "bg.toml", ".");
  ASSERT_TRUE(fine.ok()) << fine.error().message;
  EXPECT_EQ(fine.value().config.avatar.background_rgba, (std::array<int, 4>{0, 128, 255, 255}));
}

// Checked at load, naming the file and the key: not when the pipeline is
// built (a reload that failed there stopped the daemon).
TEST(ConfigValues, BadTargetsAreRefusedAtLoad) {
  TempDir dir;
  for (const char* targets : {"[\"\"]", "[\"out.avi\"]", "[\"rtp://:5004\"]", "[\"v4l2:video10\"]",
                              "[\"out/\"]", "[\"x.mp4\", \"x.mp4\"]", "[\"clip.mp4\"]"}) {
    auto loaded = parse_config(
        std::string("[input]\nsource = \"clip.mp4\"\n[output]\ntargets = ") + targets + "\n",
        "t.toml", dir.path());
    ASSERT_FALSE(loaded.ok()) << targets;
    EXPECT_EQ(loaded.error().message.rfind("t.toml: output.targets: ", 0), 0u)
        << loaded.error().message;
  }
  auto fine = parse_config("[output]\ntargets = [\"a.mp4\", \"b.mkv\", \"v4l2:/dev/video10\"]\n",
                           "t.toml", dir.path());
  ASSERT_TRUE(fine.ok()) << fine.error().message;
}

// A config that is a FIFO or a device hung (uninterruptibly); a folder read
// as empty (a run on defaults); /dev/zero grew to 1 GB.
TEST(ConfigFile, OnlyARegularFileOfBoundedSize) {
  TempDir dir;
  const std::string fifo = dir / "fifo.toml";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const std::string big = dir / "big.toml";
  std::ofstream(big) << "# " << std::string(2 << 20, 'x') << "\n";
  const auto start = std::chrono::steady_clock::now();
  for (const auto& [path, problem] : std::vector<std::pair<std::string, std::string>>{
           {fifo, "the config file is a FIFO, not a regular file"},
           {"/dev/zero", "the config file is a character device, not a regular file"},
           {dir.path().string(), "the config file is a folder, not a regular file"},
           {big, "the config file is larger than its limit of 1 MiB"}}) {
    auto loaded = load_config(path);
    ASSERT_FALSE(loaded.ok()) << path;
    EXPECT_EQ(loaded.error().message, path + ": " + problem);
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
}

TEST(ConfigFile, ARigThatIsNotARegularFileIsRefusedAtLoad) {
  TempDir dir;
  for (const std::string& rig : {std::string("/dev/zero"), dir.path().string() + "/"}) {
    auto loaded = parse_config("[avatar]\nrig = \"" + rig + "\"\n", "r.toml", dir.path());
    ASSERT_FALSE(loaded.ok()) << rig;
    EXPECT_EQ(loaded.error().message.rfind("r.toml: avatar.rig: " + rig + ": the rig file is ", 0),
              0u)
        << loaded.error().message;
  }
}

}  // namespace
}  // namespace toonface::daemon
