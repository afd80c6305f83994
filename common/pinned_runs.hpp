// Benchmarks run once per core count, each in a forked process pinned to the
// first N CPUs before any of its threads (ours, llvmpipe's) start, so every
// thread inherits the affinity.
#pragma once

#include <functional>
#include <string>

namespace toonface {

// Runs child(cores) in a pinned child process for cores = 1 and 2 (a count
// above the online CPUs is skipped with a line saying so), one after the
// other. Caller: a process with no threads yet (fork). Returns 0 when every
// child returned 0, else 1.
int run_pinned(const std::function<int(int cores)>& child);

// The CPU's model name from /proc/cpuinfo ("unknown CPU" if none).
std::string cpu_model();

}  // namespace toonface
