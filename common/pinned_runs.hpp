// Benchmarks run once per core count, each in a forked process pinned to the
// first N CPUs before any of its threads (ours, llvmpipe's) start, so every
// thread inherits the affinity.
#pragma once

#include <functional>
#include <string>

namespace toonface {

// Runs child(cores) in a pinned child process for cores = 1 and 2 (a count
// above the online CPUs is skipped with a line saying so), one after the
// other. Caller: a process whose only other thread may be a signal watcher
// (fork copies the calling thread alone). In the child SIGTERM and SIGINT
// are unblocked: their default action ends it at once, since no watcher of
// the parent's survives the fork. Returns 0 when every child returned 0,
// else 1.
int run_pinned(const std::function<int(int cores)>& child);

// Ends run_pinned() early: the running child gets `signal` and no other
// child starts. Any thread (a signal watcher's).
void stop_pinned_runs(int signal);

// The CPU's model name from /proc/cpuinfo ("unknown CPU" if none).
std::string cpu_model();

}  // namespace toonface
