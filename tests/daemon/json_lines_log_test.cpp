#include "daemon/json_lines_log.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/support/process.hpp"

namespace toonface::daemon {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> lines_of(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

TEST(JsonLinesLog, WritesOneParsableValuePerLineAndTruncates) {
  const toonface::testing::TempDir dir;
  const fs::path path = dir / "log.jsonl";
  { std::ofstream(path) << "left over from an earlier run\n"; }
  for (const auto flush : {JsonLinesLog::Flush::kAtClose, JsonLinesLog::Flush::kEveryLine}) {
    auto log = JsonLinesLog::open(path.string(), "the test log", flush);
    ASSERT_TRUE(log.ok()) << log.error().message;
    EXPECT_FALSE(log->write({{"tick", 0}, {"text", "a\nb"}}));
    if (flush == JsonLinesLog::Flush::kEveryLine) {
      EXPECT_EQ(lines_of(path).size(), 1u);
    }
    EXPECT_FALSE(log->write({{"tick", 1}}));
    ASSERT_TRUE(log->close().ok());
    const auto lines = lines_of(path);
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_EQ(nlohmann::json::parse(lines[0])["text"], "a\nb");
    EXPECT_EQ(nlohmann::json::parse(lines[1])["tick"], 1);
  }
}

TEST(JsonLinesLog, AFileThatCannotBeCreatedIsNamed) {
  const std::string path = ::testing::TempDir() + "/no such folder/log.jsonl";
  auto log = JsonLinesLog::open(path, "the track log", JsonLinesLog::Flush::kEveryLine);
  ASSERT_FALSE(log.ok());
  EXPECT_EQ(log.error().message, path + ": cannot write the track log: No such file or directory");
}

// The track log holds face landmarks: only its owner may read it, whatever
// the umask, and also when an earlier run (or someone) left it readable.
TEST(JsonLinesLog, TheFileIsCreatedAndKeptOwnerOnly) {
  const toonface::testing::TempDir dir;
  const mode_t umask_before = ::umask(022);
  const fs::path fresh = dir / "fresh.jsonl";
  const fs::path old = dir / "old.jsonl";
  { std::ofstream(old) << "{}\n"; }
  fs::permissions(old, fs::perms(0644));
  for (const fs::path& path : {fresh, old}) {
    auto log = JsonLinesLog::open(path.string(), "the track log", JsonLinesLog::Flush::kEveryLine);
    ASSERT_TRUE(log.ok()) << log.error().message;
    EXPECT_FALSE(log->write({{"frame", 0}}));
    ASSERT_TRUE(log->close().ok());
    EXPECT_EQ(fs::status(path).permissions() & fs::perms::all, fs::perms(0600)) << path;
    EXPECT_EQ(lines_of(path).size(), 1u) << path;
  }
  ::umask(umask_before);
}

// /dev/full takes the open but fails every write with ENOSPC: a full disk.
TEST(JsonLinesLog, AFailedWriteIsReportedOnceThenByClose) {
  ASSERT_TRUE(fs::exists("/dev/full")) << "this test needs Linux's /dev/full";
  for (const auto flush : {JsonLinesLog::Flush::kAtClose, JsonLinesLog::Flush::kEveryLine}) {
    auto log = JsonLinesLog::open("/dev/full", "the track log", flush);
    ASSERT_TRUE(log.ok()) << log.error().message;
    // Unflushed lines fail when the buffer first goes out: write until then.
    const nlohmann::json line = {{"pad", std::string(1000, 'x')}};
    int reported = 0;
    for (int i = 0; i < 100; ++i) {
      if (const auto failed = log->write(line)) {
        ++reported;
        EXPECT_EQ(failed->message, "/dev/full: writing the track log failed");
      }
    }
    EXPECT_EQ(reported, 1);
    const Status closed = log->close();
    ASSERT_FALSE(closed.ok());
    EXPECT_EQ(closed.error().message, "/dev/full: writing the track log failed");
  }
}

}  // namespace
}  // namespace toonface::daemon
