// Every parser of outside input behind one signature, for the libFuzzer
// harnesses (harness.cpp, one binary per target) and for the tests that
// replay saved crash inputs and seeds through the same calls
// (tests/fuzz/replay_test.cpp). A new parser of outside input (a file
// format, a URL, a protocol) gets a target here, a seed folder
// fuzz/seeds/NAME/ and a line in fuzz/CMakeLists.txt: fuzz/README.md.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace toonface::fuzz {

// Feeds `bytes` to one parser as the whole content of its file (or as the
// URL). Returns the parser's error message, or nullopt when it accepted the
// input; on acceptance a target also uses what was parsed the way the
// daemon's first frame would (a model predicts once), so a file that loads
// but cannot be used is caught too. Never throws; crashes, hangs and
// sanitizer reports are what the fuzzers look for. Not thread-safe: one
// call at a time per process (the fuzzers and the replay are single-threaded).
using TargetFunction = std::optional<std::string> (*)(std::string_view bytes);

struct Target {
  std::string_view name;  // the harness is fuzz_NAME, the seeds fuzz/seeds/NAME/
  TargetFunction run;
};

std::span<const Target> all_targets();
// nullptr when there is no target of that name.
const Target* find_target(std::string_view name);

}  // namespace toonface::fuzz
