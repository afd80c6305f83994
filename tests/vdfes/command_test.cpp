// `toonface vdfes sketches FOLDER`: a real run of the binary on a character
// folder, good and broken.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/support/data_dir.hpp"
#include "tests/support/process.hpp"
#include "tests/vdfes/small_character.hpp"

namespace toonface::testing::vdfes {
namespace {

namespace fs = std::filesystem;

TEST(VdfesCommand, SketchesPrintsEachSetsViewsAndABrokenStrokeIsOneLineAndExit1) {
  const fs::path dir = toonface::testing::binary_dir() / "vdfes_command_test";
  fs::remove_all(dir);
  fs::create_directories(dir / "blob");
  std::ofstream(dir / "blob" / "template.json") << small_template().dump(2);
  std::ofstream(dir / "blob" / "neutral.svg") << neutral();
  std::ofstream(dir / "blob" / "blink_l.svg")
      << svg(layer("lat=0 lon=0", {{"eye_l.outline", "M 30 42 h 10 v 1 h -10 Z"}}) +
             layer("lat=0 lon=90", {}));
  const std::string cmd =
      shell_quote(toonface_exe()) + " vdfes sketches " + shell_quote((dir / "blob").string());
  const CommandResult good = run(cmd, dir, "good");
  EXPECT_EQ(good.exit_code, 0) << good.err;
  EXPECT_NE(good.out.find("blob: 5 components, 2 sets"), std::string::npos) << good.out;
  EXPECT_NE(good.out.find("lat=0 lon=0        5 strokes"), std::string::npos) << good.out;
  EXPECT_NE(good.out.find("set blink_l:"), std::string::npos) << good.out;

  auto front = kFront;
  front["eye_l.outlne"] = "M 0 0 L 5 5 L 0 5 Z";
  std::ofstream(dir / "blob" / "neutral.svg") << neutral(front);
  const CommandResult bad = run(cmd, dir, "bad");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_EQ(bad.out, "");
  const auto lines = lines_of(bad.err);
  ASSERT_EQ(lines.size(), 1u) << bad.err;
  EXPECT_NE(lines[0].find("neutral.svg: layer 'lat=0 lon=0': path 'eye_l.outlne': unknown label: "
                          "component 'eye_l' has no stroke 'outlne' (outline)"),
            std::string::npos)
      << lines[0];
  fs::remove_all(dir);
}

// The shipped character is what its script writes, byte for byte, and
// passes the checks.
TEST(VdfesCommand, TheKidsSketchesAreWhatTheirScriptWritesAndTheyRead) {
  const fs::path dir = toonface::testing::binary_dir() / "vdfes_author_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path shipped = source_dir() / "models" / "vdfes" / "kid";
  const CommandResult authored =
      run("python3 " + shell_quote((source_dir() / "models" / "vdfes" / "author_kid.py").string()) +
              " " + shell_quote((dir / "kid").string()),
          dir, "author");
  ASSERT_EQ(authored.exit_code, 0) << authored.err;
  int files = 0;
  for (const auto& e : fs::directory_iterator(shipped)) {
    ++files;
    EXPECT_EQ(read_file(e.path()), read_file(dir / "kid" / e.path().filename()))
        << e.path().filename() << " differs from what author_kid.py writes: rerun it";
  }
  EXPECT_EQ(files, 6);  // template, four sets, truth
  const CommandResult read =
      run(shell_quote(toonface_exe()) + " vdfes sketches " + shell_quote(shipped.string()), dir,
          "sketches");
  EXPECT_EQ(read.exit_code, 0) << read.err;
  EXPECT_NE(read.out.find("kid: 15 components, 4 sets, grid 3 latitudes x 5 longitudes"),
            std::string::npos)
      << read.out;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace toonface::testing::vdfes
