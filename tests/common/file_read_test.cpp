#include "common/file_read.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "common/json_file.hpp"
#include "tests/support/process.hpp"

namespace toonface {
namespace {

using testing::TempDir;

// Each refusal comes at once: a FIFO used to block the open until a writer
// came, /dev/zero was read until memory ran out.
template <typename F>
double seconds_of(F&& f) {
  const auto start = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

TEST(ReadRegularFile, ReadsARegularFileWhole) {
  TempDir dir;
  const std::string path = dir / "a.toml";
  std::ofstream(path) << "[log]\nlevel = \"debug\"\n";
  auto text = read_regular_file(path, kMaxConfigBytes, "config file");
  ASSERT_TRUE(text.ok()) << text.error().message;
  EXPECT_EQ(text.value(), "[log]\nlevel = \"debug\"\n");
}

TEST(ReadRegularFile, MissingFileNamesItAndWhy) {
  auto text = read_regular_file("/nonexistent/a.toml", kMaxConfigBytes, "config file");
  ASSERT_FALSE(text.ok());
  EXPECT_EQ(text.error().message,
            "/nonexistent/a.toml: cannot read the config file: No such file or directory");
}

TEST(ReadRegularFile, FolderIsRefusedNotReadAsEmpty) {
  TempDir dir;
  auto text = read_regular_file(dir.path().string(), kMaxConfigBytes, "config file");
  ASSERT_FALSE(text.ok());
  EXPECT_EQ(text.error().message,
            dir.path().string() + ": the config file is a folder, not a regular file");
}

TEST(ReadRegularFile, FifoIsRefusedWithoutWaitingForAWriter) {
  TempDir dir;
  const std::string fifo = dir / "fifo.json";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  Result<std::string> text = Error{""};
  const double s = seconds_of([&] { text = read_regular_file(fifo, kMaxRigBytes, "rig file"); });
  ASSERT_FALSE(text.ok());
  EXPECT_EQ(text.error().message, fifo + ": the rig file is a FIFO, not a regular file");
  EXPECT_LT(s, 1.0);
  EXPECT_FALSE(check_regular_file(fifo, kMaxDlibModelBytes, "model file").ok());
}

TEST(ReadRegularFile, DeviceIsRefusedNotReadForEver) {
  Result<std::string> text = Error{""};
  const double s =
      seconds_of([&] { text = read_regular_file("/dev/zero", kMaxConfigBytes, "config file"); });
  ASSERT_FALSE(text.ok());
  EXPECT_EQ(text.error().message,
            "/dev/zero: the config file is a character device, not a regular file");
  EXPECT_LT(s, 1.0);
  const Status checked = check_regular_file("/dev/zero", kMaxDlibModelBytes, "model file");
  ASSERT_FALSE(checked.ok());
  EXPECT_EQ(checked.error().message,
            "/dev/zero: the model file is a character device, not a regular file");
}

TEST(ReadRegularFile, FileOverTheLimitIsRefused) {
  TempDir dir;
  const std::string path = dir / "big.toml";
  std::ofstream(path) << std::string(1025, '#');
  EXPECT_TRUE(read_regular_file(path, 1025, "config file").ok());
  auto text = read_regular_file(path, 1024, "config file");
  ASSERT_FALSE(text.ok());
  EXPECT_EQ(text.error().message,
            path + ": the config file is larger than its limit of 1024 bytes");
  EXPECT_FALSE(check_regular_file(path, 1024, "config file").ok());
  EXPECT_TRUE(check_regular_file(path, 1025, "config file").ok());
}

// /proc files are regular but report size 0 and may be any length: the
// limit holds on what is read, not on what fstat says.
TEST(ReadRegularFile, LimitHoldsForFilesThatReportNoSize) {
  auto small = read_regular_file("/proc/self/status", kMaxConfigBytes, "config file");
  ASSERT_TRUE(small.ok()) << small.error().message;
  EXPECT_GT(small.value().size(), 100u);
  auto cut = read_regular_file("/proc/self/status", 10, "config file");
  ASSERT_FALSE(cut.ok());
  EXPECT_NE(cut.error().message.find("larger than its limit of 10 bytes"), std::string::npos);
}

TEST(ParseJson, DeepNestingIsRefusedNotAStackOverflow) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  auto doc = parse_json(deep, "deep.json");
  ASSERT_FALSE(doc.ok());
  EXPECT_EQ(doc.error().message, "deep.json: JSON nested deeper than 64 levels");
  const std::string objects = [] {
    std::string s;
    for (int i = 0; i < 100000; ++i) s += "{\"a\":";
    return s + "1" + std::string(100000, '}');
  }();
  EXPECT_FALSE(parse_json(objects, "deep.json").ok());
}

TEST(ParseJson, NestingUpToTheLimitIsFine) {
  const std::string at_limit = std::string(64, '[') + std::string(64, ']');
  auto doc = parse_json(at_limit, "ok.json");
  ASSERT_TRUE(doc.ok()) << doc.error().message;
  EXPECT_TRUE(doc.value().is_array());
  const std::string over = std::string(65, '[') + std::string(65, ']');
  EXPECT_FALSE(parse_json(over, "over.json").ok());
}

// get<int>() of 1e300 is undefined behaviour; no file of ours has a
// number anywhere near the bound.
TEST(ParseJson, HugeNumbersAreRefused) {
  for (const char* text :
       {R"({"version": 1e300})", R"({"n": [1, -2e9]})", R"({"count": 18446744073709551615})"}) {
    auto doc = parse_json(text, "n.json");
    ASSERT_FALSE(doc.ok()) << text;
    EXPECT_NE(doc.error().message.find("n.json: number "), std::string::npos)
        << doc.error().message;
  }
  auto fine = parse_json(R"({"a": 5220.5, "b": [-1e9, 1e9], "c": 0.0001})", "ok.json");
  ASSERT_TRUE(fine.ok()) << fine.error().message;
  EXPECT_DOUBLE_EQ(fine.value()["a"].get<double>(), 5220.5);
}

TEST(ParseJson, InvalidJsonNamesTheFile) {
  auto doc = parse_json("{\"format\": ", "cut.json");
  ASSERT_FALSE(doc.ok());
  EXPECT_EQ(doc.error().message.rfind("cut.json: not valid JSON (", 0), 0u) << doc.error().message;
}

TEST(ReadJsonFile, ReadsAndParsesTheShippedModels) {
  for (const char* name :
       {"pose_geometric.json", "smile_svm.json", "emotion_svm.json", "pdm_68.json",
        "face3d_68.json", "box_mapping.json", "rigs/kid.json", "rigs/cat.json"}) {
    const std::string path = std::string(TOONFACE_SOURCE_DIR) + "/models/" + name;
    auto doc = read_json_file(path, kMaxJsonModelBytes, "model file");
    EXPECT_TRUE(doc.ok()) << (doc.ok() ? "" : doc.error().message);
  }
}

}  // namespace
}  // namespace toonface
