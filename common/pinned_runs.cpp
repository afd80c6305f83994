#include "common/pinned_runs.hpp"

#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>

namespace toonface {

int run_pinned(const std::function<int(int cores)>& child) {
  const long online = sysconf(_SC_NPROCESSORS_ONLN);
  int status_all = 0;
  for (int cores : {1, 2}) {
    if (cores > online) {
      std::printf("(skipping %d cores: only %ld online)\n", cores, online);
      continue;
    }
    std::fflush(stdout);
    const pid_t pid = fork();
    if (pid == 0) {
      cpu_set_t set;
      CPU_ZERO(&set);
      for (int c = 0; c < cores; ++c) CPU_SET(c, &set);
      sched_setaffinity(0, sizeof set, &set);
      const int code = child(cores);
      std::fflush(stdout);
      std::fflush(stderr);
      _exit(code);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) status_all = 1;
  }
  return status_all;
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
