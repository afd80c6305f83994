#include "common/pinned_runs.hpp"

#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <fstream>

namespace toonface {
namespace {

// Set before the child's pid is read, read after it is stored: whichever of
// stop_pinned_runs() and the fork comes second sees the other.
std::atomic<int> g_stop_signal{0};
std::atomic<pid_t> g_child{0};

}  // namespace

int run_pinned(const std::function<int(int cores)>& child) {
  const long online = sysconf(_SC_NPROCESSORS_ONLN);
  int status_all = 0;
  for (int cores : {1, 2}) {
    if (g_stop_signal.load() != 0) return 1;
    if (cores > online) {
      std::printf("(skipping %d cores: only %ld online)\n", cores, online);
      continue;
    }
    std::fflush(stdout);
    const pid_t pid = fork();
    if (pid == 0) {
      sigset_t stop;
      sigemptyset(&stop);
      sigaddset(&stop, SIGTERM);
      sigaddset(&stop, SIGINT);
      pthread_sigmask(SIG_UNBLOCK, &stop, nullptr);
      cpu_set_t set;
      CPU_ZERO(&set);
      for (int c = 0; c < cores; ++c) CPU_SET(c, &set);
      sched_setaffinity(0, sizeof set, &set);
      const int code = child(cores);
      std::fflush(stdout);
      std::fflush(stderr);
      _exit(code);
    }
    if (pid > 0) {
      g_child = pid;
      if (const int signal_number = g_stop_signal.load(); signal_number != 0)
        kill(pid, signal_number);
    }
    // Waited for without reaping first, so that stop_pinned_runs() never
    // signals a pid the system has already given to another process.
    int status = 0;
    if (pid > 0) {
      siginfo_t info{};
      while (waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOWAIT) < 0 &&
             errno == EINTR) {
      }
      g_child = 0;
      waitpid(pid, &status, 0);
    }
    if (pid < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) status_all = 1;
  }
  return status_all;
}

void stop_pinned_runs(int signal) {
  g_stop_signal = signal;
  if (const pid_t child = g_child.load(); child > 0) kill(child, signal);
}

std::string cpu_model() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpuinfo, line)) {
    if (line.starts_with("model name")) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(colon + 2);
    }
  }
  return "unknown CPU";
}

}  // namespace toonface
