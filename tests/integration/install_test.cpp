// `cmake --install` of this build into temp folders, as a user or a package
// installs it: the installed binary must use only what was installed, even
// with the checkout it was built from still on disk, and a reinstall must
// keep the user's config.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "tests/integration/helpers.hpp"
#include "tests/support/data_dir.hpp"

namespace toonface::testing {
namespace {

namespace fs = std::filesystem;

// Installs the build tree under `prefix`, staged in `destdir` when not empty.
// Every install here is inside a TempDir: never into the machine's /usr or
// /etc, even when a broken rule ignores the prefix (DESTDIR catches those).
CommandResult install(const TempDir& dir, const std::string& prefix,
                      const std::string& destdir = "") {
  const std::string env =
      destdir.empty() ? "env -u DESTDIR " : "env DESTDIR=" + shell_quote(destdir) + " ";
  return run(env + shell_quote(TOONFACE_CMAKE_COMMAND) + " --install " +
                 shell_quote(binary_dir().string()) + " --prefix " + shell_quote(prefix),
             dir.path(), "install");
}

// The installed binary, run without $TOONFACE_MODELS (which would win over
// everything this file checks).
CommandResult run_installed(const TempDir& dir, const std::string& exe, const std::string& args) {
  return run("env -u TOONFACE_MODELS " + shell_quote(exe) + " " + args, dir.path(), "installed");
}

// The value of `key=` in a unit file, "" when absent.
std::string unit_value(const std::string& unit_text, const std::string& key) {
  for (const auto& line : lines_of(unit_text))
    if (line.rfind(key + "=", 0) == 0) return line.substr(key.size() + 1);
  return {};
}

// The build tree's binary read the checkout's models/ whenever the checkout
// existed, installed or not. Staged in DESTDIR, as a package build does, so
// the binary also runs from a prefix moved after installing.
TEST(Install, InstalledBinaryReadsOnlyTheInstalledModels) {
  TempDir dir;
  const std::string root = dir / "root";
  const auto installed = install(dir, "/usr", root);
  ASSERT_EQ(installed.exit_code, 0) << installed.out << installed.err;
  ASSERT_TRUE(fs::exists(source_dir() / "models" / "rigs" / "kid.json"));
  const std::string exe = root + "/usr/bin/toonface";
  const std::string models = root + "/usr/share/toonface/models";

  const auto good = run_installed(dir, exe, "render --size 64x64 --out " + (dir / "a.png"));
  ASSERT_EQ(good.exit_code, 0) << good.err;
  EXPECT_TRUE(fs::exists(dir / "a.png"));

  // Only the installed copy is damaged: the checkout's is still whole.
  const std::string rig = models + "/rigs/kid.json";
  std::ofstream(rig, std::ios::trunc) << "{ not json";
  const auto bad = run_installed(dir, exe, "render --size 64x64 --out " + (dir / "b.png"));
  EXPECT_EQ(bad.exit_code, 1) << bad.err;
  const auto errors = error_lines(bad.err);
  ASSERT_EQ(errors.size(), 1u) << bad.err;
  EXPECT_NE(errors[0].find(rig), std::string::npos) << errors[0];

  // The tracker's models too, through the installed config: one missing
  // file is a config error naming the installed path.
  const std::string pose = models + "/pose_geometric.json";
  fs::remove(pose);
  const auto run_bad =
      run_installed(dir, exe, "run --config " + shell_quote(root + "/etc/toonface/toonface.toml"));
  EXPECT_EQ(run_bad.exit_code, 2) << run_bad.err;
  const auto run_errors = error_lines(run_bad.err);
  ASSERT_EQ(run_errors.size(), 1u) << run_bad.err;
  EXPECT_NE(run_errors[0].find(pose), std::string::npos) << run_errors[0];
}

// `cmake --install` used to overwrite /etc/toonface/toonface.toml.
TEST(Install, KeepsAnEditedConfig) {
  TempDir dir;
  const std::string root = dir / "root";
  ASSERT_EQ(install(dir, "/usr", root).exit_code, 0);
  const std::string config = root + "/etc/toonface/toonface.toml";
  const std::string shipped = read_file(source_dir() / "config" / "toonface.toml");
  ASSERT_TRUE(read_file(config) == shipped) << config << " is not config/toonface.toml";

  const std::string edited = shipped + "# edited by the user\n";
  std::ofstream(config, std::ios::trunc) << edited;
  const auto again = install(dir, "/usr", root);
  ASSERT_EQ(again.exit_code, 0) << again.out << again.err;
  EXPECT_TRUE(read_file(config) == edited) << "the edited " << config << " was overwritten";
  EXPECT_TRUE(read_file(config + ".default") == shipped) << config << ".default: not the default";
  EXPECT_NE(again.out.find("Kept: " + config), std::string::npos) << again.out;

  // A config never edited (equal to the previous default) takes the new one.
  const std::string old_default = "# an older default\n";
  std::ofstream(config, std::ios::trunc) << old_default;
  std::ofstream(config + ".default", std::ios::trunc) << old_default;
  ASSERT_EQ(install(dir, "/usr", root).exit_code, 0);
  EXPECT_TRUE(read_file(config) == shipped) << "the unedited " << config << " was not updated";
  EXPECT_TRUE(read_file(config + ".default") == shipped) << config << ".default: not the default";
}

// The unit named /usr/local/bin/toonface and /etc/toonface whatever the
// prefix. The system prefixes keep the config in /etc/toonface
// (cmake/config-dir.cmake); any other prefix's is in PREFIX/etc, and the unit
// says so.
TEST(Install, UnitAndDocsFollowThePrefix) {
  TempDir dir;
  for (const std::string system_prefix : {"/usr", "/usr/local"}) {
    const std::string root = dir / ("root-" + fs::path(system_prefix).filename().string());
    ASSERT_EQ(install(dir, system_prefix, root).exit_code, 0);
    const std::string unit =
        read_file(root + system_prefix + "/lib/systemd/system/toonface.service");
    ASSERT_EQ(unit_value(unit, "ExecStart"),
              system_prefix + "/bin/toonface run --config /etc/toonface/toonface.toml")
        << unit;
    ASSERT_TRUE(fs::exists(root + "/etc/toonface/toonface.toml"));
    ASSERT_TRUE(fs::exists(root + system_prefix + "/bin/toonface"));
  }

  const std::string prefix = dir / "prefix";
  const auto installed = install(dir, prefix);
  ASSERT_EQ(installed.exit_code, 0) << installed.out << installed.err;
  const std::string unit = read_file(prefix + "/lib/systemd/system/toonface.service");
  const std::string exe = prefix + "/bin/toonface";
  const std::string config = prefix + "/etc/toonface/toonface.toml";
  EXPECT_EQ(unit_value(unit, "ExecStart"), exe + " run --config " + config) << unit;
  EXPECT_TRUE(fs::exists(exe));
  EXPECT_TRUE(fs::exists(config));
  const std::string docs = prefix + "/share/doc/toonface";
  EXPECT_EQ(unit_value(unit, "Documentation"), "file://" + docs + "/README.md");

  // Every docs/*.md and models/README.md path the README names is there
  // beside it.
  const std::string readme = read_file(docs + "/README.md");
  static const std::regex named("`((docs|models)/[A-Za-z0-9_./-]+\\.md)`");
  int checked = 0;
  for (auto it = std::sregex_iterator(readme.begin(), readme.end(), named);
       it != std::sregex_iterator(); ++it, ++checked)
    EXPECT_TRUE(fs::exists(docs + "/" + (*it)[1].str())) << (*it)[1].str();
  EXPECT_GE(checked, 5);
}

// The installed unit scored 8.3 EXPOSED in `systemd-analyze security`. Its
// sandbox must score at most 2.0 and still let the daemon do its job: open
// the V4L2 nodes (no PrivateDevices=, which hides them), JIT llvmpipe's
// shaders (no MemoryDenyWriteExecute=). tests/v4l2/guest.sh's group
// "service" runs it under systemd for real.
TEST(Install, ServiceIsLockedDown) {
  TempDir dir;
  if (run("systemd-analyze --version", dir.path(), "version").exit_code != 0)
    GTEST_SKIP() << "systemd-analyze not found (Debian package systemd): the unit's score is "
                    "not checked";
  const std::string prefix = dir / "prefix";
  const auto installed = install(dir, prefix);
  ASSERT_EQ(installed.exit_code, 0) << installed.out << installed.err;
  const std::string unit_path = prefix + "/lib/systemd/system/toonface.service";
  const std::string unit = read_file(unit_path);

  const auto analyzed =
      run("systemd-analyze security --offline=true " + shell_quote(unit_path), dir.path(), "score");
  ASSERT_EQ(analyzed.exit_code, 0) << analyzed.out << analyzed.err;
  // Anything on stderr is a key systemd does not know (a typo: the setting
  // is silently dropped) or a value it cannot parse.
  EXPECT_EQ(analyzed.err, "") << unit;
  static const std::regex overall("Overall exposure level for toonface\\.service: ([0-9.]+) ");
  std::smatch score;
  ASSERT_TRUE(std::regex_search(analyzed.out, score, overall)) << analyzed.out;
  EXPECT_LE(std::stod(score[1].str()), 2.0) << analyzed.out;

  EXPECT_EQ(unit_value(unit, "DeviceAllow"), "char-video4linux rw") << unit;
  EXPECT_EQ(unit_value(unit, "PrivateDevices"), "") << unit;
  EXPECT_EQ(unit_value(unit, "MemoryDenyWriteExecute"), "") << unit;
  EXPECT_EQ(unit_value(unit, "UMask"), "0077") << unit;
}

}  // namespace
}  // namespace toonface::testing
