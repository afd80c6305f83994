// The fuzz targets (fuzz/targets.hpp) outside the fuzzer: the saved crash
// inputs of fuzz/crashes/TARGET/ must be refused with an error, without a
// crash; the seeds (fuzz/seeds/TARGET/) and the shipped files must give the
// answer their names say, which is also what shows that each target feeds
// the parser it is named after. Runs in the normal build (the daemon's own
// objects) and in fuzz/run.sh's build (the parsers under ASan + UBSan, with
// their libraries' assertions on).
//
// Each input runs in a child process, so that a crash is reported as that
// input's failure and the other inputs still run.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "fuzz/targets.hpp"

// GCC says __SANITIZE_ADDRESS__, clang __has_feature.
#if defined(__SANITIZE_ADDRESS__)
#define TOONFACE_REPLAY_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TOONFACE_REPLAY_ASAN 1
#endif
#endif

namespace toonface::fuzz {
namespace {

namespace fs = std::filesystem;

const fs::path kFuzzDir = fs::path(TOONFACE_SOURCE_DIR) / "fuzz";

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

enum class Outcome { kRejected, kAccepted, kCrashed, kHung };

struct Attempt {
  Outcome outcome;
  std::string detail;  // the error, or how the child ended
  long peak_rss_mb = 0;
};

// A bad count in a model file can ask for gigabytes (libsvm's total_sv
// 1e9 takes 8 GB and minutes before it fails): the child gets 2 GB, as the
// fuzzers do (fuzz/run.sh), and a larger allocation fails there. Under ASan,
// whose shadow memory needs an address space of terabytes, the limit is
// max_allocation_size_mb below instead.
void limit_memory() {
#if !defined(TOONFACE_REPLAY_ASAN)
  const rlimit limit{2048ul << 20, 2048ul << 20};
  setrlimit(RLIMIT_AS, &limit);
#endif
}

constexpr int kExitRejected = 40;
constexpr int kExitAccepted = 41;

Attempt run_isolated(const Target& target, const std::string& bytes) {
  // The child reports the parser's message through a pipe (its stderr
  // carries any sanitizer report to ctest's output).
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) return {Outcome::kCrashed, "pipe() failed"};
  const pid_t pid = fork();
  if (pid == 0) {
    close(pipe_fds[0]);
    limit_memory();
    const std::optional<std::string> error = target.run(bytes);
    if (error) {
      const ssize_t ignored = write(pipe_fds[1], error->data(), error->size());
      (void)ignored;
    }
    _exit(error ? kExitRejected : kExitAccepted);
  }
  close(pipe_fds[1]);
  if (pid < 0) {
    close(pipe_fds[0]);
    return {Outcome::kCrashed, "fork() failed"};
  }
  // A parse takes milliseconds (seconds under ASan for the shipped emotion
  // model); half a minute means it hangs.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  std::string message;
  int status = 0;
  rusage usage{};
  bool ended = false;
  while (!ended) {
    pollfd p{pipe_fds[0], POLLIN, 0};
    if (poll(&p, 1, 5) > 0) {
      char buffer[4096];
      const ssize_t n = read(pipe_fds[0], buffer, sizeof buffer);
      if (n > 0) message.append(buffer, static_cast<size_t>(n));
    }
    ended = wait4(pid, &status, WNOHANG, &usage) == pid;
    if (!ended && std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      close(pipe_fds[0]);
      return {Outcome::kHung, "still running after 30 s"};
    }
  }
  char buffer[4096];
  for (ssize_t n; (n = read(pipe_fds[0], buffer, sizeof buffer)) > 0;)
    message.append(buffer, static_cast<size_t>(n));
  close(pipe_fds[0]);
  const long peak_rss_mb = usage.ru_maxrss / 1024;
  if (WIFEXITED(status) && WEXITSTATUS(status) == kExitRejected)
    return {Outcome::kRejected, message, peak_rss_mb};
  if (WIFEXITED(status) && WEXITSTATUS(status) == kExitAccepted)
    return {Outcome::kAccepted, "", peak_rss_mb};
  if (WIFSIGNALED(status))
    return {Outcome::kCrashed, std::string("killed by ") + strsignal(WTERMSIG(status)),
            peak_rss_mb};
  return {Outcome::kCrashed,
          "exit code " + std::to_string(WEXITSTATUS(status)) +
              " (a sanitizer report or an abort: see the output above)",
          peak_rss_mb};
}

std::string describe(const Attempt& run) {
  switch (run.outcome) {
    case Outcome::kRejected:
      return "rejected: " + run.detail;
    case Outcome::kAccepted:
      return "accepted";
    case Outcome::kCrashed:
      return "crashed: " + run.detail;
    case Outcome::kHung:
      return "hung: " + run.detail;
  }
  return "?";
}

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && entry.path().filename().string().front() != '.')
      files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// fuzz/known-crashes.txt's "file" lines: saved inputs (relative to
// fuzz/crashes/) whose fix is under way, and what they are.
std::map<std::string, std::string> known_crash_files() {
  std::map<std::string, std::string> known;
  std::istringstream in(read_file(kFuzzDir / "known-crashes.txt"));
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    std::string kind, file, why;
    fields >> kind >> file;
    std::getline(fields >> std::ws, why);
    if (kind == "file") known[file] = why;
  }
  return known;
}

std::vector<std::string> target_names() {
  std::vector<std::string> names;
  for (const Target& t : all_targets()) names.emplace_back(t.name);
  return names;
}

class FuzzTarget : public ::testing::TestWithParam<std::string> {
 protected:
  const Target& target() const { return *find_target(GetParam()); }
};

// The seeds are named for what the parser must say: valid-* accepted, bad-*
// refused. A target wired to the wrong parser fails here.
TEST_P(FuzzTarget, SeedsGiveTheAnswerTheirNamesSay) {
  const std::vector<fs::path> seeds = files_in(kFuzzDir / "seeds" / GetParam());
  ASSERT_FALSE(seeds.empty()) << "no seeds in fuzz/seeds/" << GetParam();
  int valid = 0;
  for (const fs::path& seed : seeds) {
    const std::string name = seed.filename().string();
    const Attempt run = run_isolated(target(), read_file(seed));
    if (name.starts_with("valid-")) {
      ++valid;
      EXPECT_EQ(run.outcome, Outcome::kAccepted) << seed << ": " << describe(run);
    } else {
      EXPECT_TRUE(name.starts_with("bad-")) << seed << ": seeds are named valid-* or bad-*";
      EXPECT_EQ(run.outcome, Outcome::kRejected) << seed << ": " << describe(run);
      // One line naming the input, as every error toonface prints.
      EXPECT_EQ(run.detail.find('\n'), std::string::npos) << seed << ": " << run.detail;
      // The URL parser's messages start with the URL; the file parsers' name
      // the file: the targets call it fuzz*, but for dlib's model, which is
      // read from a memory file.
      const std::string bytes = read_file(seed);
      const bool named = GetParam() == "output_url" ? run.detail.starts_with(bytes)
                         : GetParam() == "shape_predictor"
                             ? run.detail.starts_with("/proc/self/fd/")
                             : run.detail.find("fuzz") != std::string::npos;
      EXPECT_TRUE(named) << seed << ": the error does not name its input: " << run.detail;
    }
  }
  EXPECT_GT(valid, 0) << "fuzz/seeds/" << GetParam() << " has no valid-* seed";
}

TEST_P(FuzzTarget, SavedCrashInputsAreRefusedWithoutCrashing) {
  const std::map<std::string, std::string> known = known_crash_files();
  for (const fs::path& input : files_in(kFuzzDir / "crashes" / GetParam())) {
    const std::string key = GetParam() + "/" + input.filename().string();
    const Attempt run = run_isolated(target(), read_file(input));
    const auto k = known.find(key);
    if (k != known.end()) {
      // Reported, not failed, until the fix lands and its line goes.
      // A build without sanitizers may pass undefined behaviour unseen, so a
      // refusal here does not mean fixed: fuzz/run.sh's replay is the judge.
      std::cout << "[ KNOWN    ] " << key << " (" << k->second << "): " << describe(run)
                << (run.outcome == Outcome::kRejected
                        ? "; once its fix has landed, remove its line from fuzz/known-crashes.txt"
                        : "")
                << "\n";
      continue;
    }
    EXPECT_EQ(run.outcome, Outcome::kRejected) << "fuzz/crashes/" << key << ": " << describe(run);
    // Refused, but not after taking the memory a bad count asks for (the
    // child starts with this process's own few tens of MB).
    EXPECT_LT(run.peak_rss_mb, 256) << "fuzz/crashes/" << key << ": a " << read_file(input).size()
                                    << "-byte input took " << run.peak_rss_mb << " MB";
  }
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzTarget, ::testing::ValuesIn(target_names()),
                         [](const auto& info) { return info.param; });

TEST(FuzzTargets, KnownCrashLinesNameSavedInputs) {
  for (const auto& [file, why] : known_crash_files())
    EXPECT_TRUE(fs::is_regular_file(kFuzzDir / "crashes" / file))
        << "fuzz/known-crashes.txt names fuzz/crashes/" << file << ", which does not exist";
}

// The files toonface ships, through the same calls: what the fuzzers start
// from (fuzz/run.sh adds them to the seeds) is accepted, so the text entry
// points read the files as the daemon's loaders do.
TEST(FuzzTargets, ShippedFilesAreAccepted) {
  const fs::path source(TOONFACE_SOURCE_DIR);
  const std::vector<std::pair<std::string, fs::path>> shipped = {
      {"config", source / "config/toonface.toml"},
      {"rig", source / "models/rigs/kid.json"},
      {"rig", source / "models/rigs/cat.json"},
      {"pose_model", source / "models/pose_geometric.json"},
      {"pdm", source / "models/pdm_68.json"},
      {"face3d", source / "models/face3d_68.json"},
      {"box_mapping", source / "models/box_mapping.json"},
      {"smile_model", source / "models/smile_svm.json"},
      {"emotion_model", source / "models/emotion_svm.json"},
      {"organ_library", source / "models/portrait/organs.json"},
      {"face_stats", source / "models/portrait/face_stats.json"},
  };
  for (const auto& [name, path] : shipped) {
    const Target* target = find_target(name);
    ASSERT_NE(target, nullptr) << name;
    const Attempt run = run_isolated(*target, read_file(path));
    EXPECT_EQ(run.outcome, Outcome::kAccepted) << name << " " << path << ": " << describe(run);
  }
}

}  // namespace
}  // namespace toonface::fuzz

#if defined(TOONFACE_REPLAY_ASAN)
// An allocation above 2 GB is reported as an error rather than made (see
// limit_memory()).
extern "C" const char* __asan_default_options() {
  return "max_allocation_size_mb=2048";
}
#endif
