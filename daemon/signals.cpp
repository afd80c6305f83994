#include "daemon/signals.hpp"

#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <ctime>
#include <mutex>
#include <vector>

#include "common/check.hpp"
#include "daemon/logging.hpp"

namespace toonface::daemon {
namespace {

// SIGUSR2: the daemon's "make the portrait again", and what the destructors
// send to end the waiting thread (SignalWatcher tells the two apart).
sigset_t control_set() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGHUP);
  sigaddset(&set, SIGUSR1);
  sigaddset(&set, SIGUSR2);
  return set;
}

// StopOnSignal's state: one per process. The mutex orders the hooks'
// registration against the stop, so that each hook runs exactly once.
std::atomic<int> g_stop_signal{0};
std::mutex g_mutex;
std::vector<const std::function<void()>*> g_hooks;
std::vector<const std::filesystem::path*> g_partial_outputs;

const char* signal_name(int signal_number) {
  return signal_number == SIGINT ? "SIGINT" : signal_number == SIGTERM ? "SIGTERM" : "a signal";
}

// The command did not stop by itself: what it was writing goes, then the
// process, without running anything of the other threads'.
[[noreturn]] void force_exit(int signal_number) {
  std::size_t removed = 0;
  {
    std::lock_guard lock(g_mutex);
    for (const std::filesystem::path* path : g_partial_outputs) {
      std::error_code ignored;
      if (std::filesystem::remove_all(*path, ignored) > 0) ++removed;
    }
  }
  print_warning(std::string("stopped by ") + signal_name(signal_number) +
                (removed > 0 ? " (its unfinished output removed)" : ""));
  _exit(128 + signal_number);
}

}  // namespace

void block_control_signals() {
  const sigset_t set = control_set();
  TOONFACE_CHECK(pthread_sigmask(SIG_BLOCK, &set, nullptr) == 0, "pthread_sigmask failed");
}

SignalWatcher::SignalWatcher(std::function<void()> on_stop, std::function<void()> on_reload,
                             std::function<void()> on_recalibrate,
                             std::function<void()> on_rebuild) {
  thread_ =
      std::thread([this, on_stop = std::move(on_stop), on_reload = std::move(on_reload),
                   on_recalibrate = std::move(on_recalibrate), on_rebuild = std::move(on_rebuild)] {
        const sigset_t set = control_set();
        for (;;) {
          int signal_number = 0;
          if (sigwait(&set, &signal_number) != 0) continue;
          if (signal_number == SIGUSR2) {
            if (ending_.load()) return;
            if (on_rebuild) on_rebuild();
          } else if (signal_number == SIGHUP) {
            if (on_reload) on_reload();
          } else if (signal_number == SIGUSR1) {
            if (on_recalibrate) on_recalibrate();
          } else if (on_stop) {
            on_stop();
          }
        }
      });
}

SignalWatcher::~SignalWatcher() {
  ending_ = true;
  pthread_kill(thread_.native_handle(), SIGUSR2);
  thread_.join();
}

StopOnSignal::StopOnSignal() {
  thread_ = std::thread([] {
    const sigset_t set = control_set();
    int stopped_by = 0;
    bool grace_running = false;
    timespec deadline{};
    for (;;) {
      int signal_number = 0;
      if (!grace_running) {
        if (sigwait(&set, &signal_number) != 0) continue;
      } else {
        // The command's grace, measured from the first signal.
        timespec now{};
        clock_gettime(CLOCK_MONOTONIC, &now);
        const long left_ns =
            (deadline.tv_sec - now.tv_sec) * 1000000000L + deadline.tv_nsec - now.tv_nsec;
        const timespec wait{std::max(0L, left_ns) / 1000000000L,
                            std::max(0L, left_ns) % 1000000000L};
        signal_number = left_ns > 0 ? sigtimedwait(&set, nullptr, &wait) : -1;
        if (signal_number < 0) {
          if (left_ns > 0 && errno != EAGAIN) continue;  // EINTR
          // Over: a command with an OnStop said it stops by itself.
          std::unique_lock lock(g_mutex);
          if (g_hooks.empty()) {
            lock.unlock();
            force_exit(stopped_by);
          }
          grace_running = false;
          continue;
        }
      }
      if (signal_number == SIGUSR2) return;
      if (signal_number != SIGTERM && signal_number != SIGINT) continue;  // SIGHUP, SIGUSR1
      if (stopped_by != 0) force_exit(stopped_by);                        // a second one
      stopped_by = signal_number;
      grace_running = true;
      clock_gettime(CLOCK_MONOTONIC, &deadline);
      deadline.tv_sec += kStopGraceMs / 1000;
      deadline.tv_nsec += (kStopGraceMs % 1000) * 1000000L;
      if (deadline.tv_nsec >= 1000000000L) {
        deadline.tv_sec += 1;
        deadline.tv_nsec -= 1000000000L;
      }
      std::lock_guard lock(g_mutex);
      g_stop_signal = signal_number;
      for (const auto* hook : g_hooks) (*hook)();
    }
  });
}

StopOnSignal::~StopOnSignal() {
  pthread_kill(thread_.native_handle(), SIGUSR2);
  thread_.join();
}

bool stop_requested() {
  return g_stop_signal.load() != 0;
}

std::string stop_signal_name() {
  return signal_name(g_stop_signal.load());
}

int stop_exit_code() {
  const int signal_number = g_stop_signal.load();
  return signal_number != 0 ? 128 + signal_number : 1;
}

OnStop::OnStop(std::function<void()> hook) : hook_(std::move(hook)) {
  std::lock_guard lock(g_mutex);
  g_hooks.push_back(&hook_);
  if (g_stop_signal.load() != 0) hook_();
}

OnStop::~OnStop() {
  std::lock_guard lock(g_mutex);
  std::erase(g_hooks, &hook_);
}

PartialOutput::PartialOutput(std::filesystem::path path) : path_(std::move(path)) {
  std::lock_guard lock(g_mutex);
  g_partial_outputs.push_back(&path_);
}

PartialOutput::~PartialOutput() {
  std::lock_guard lock(g_mutex);
  std::erase(g_partial_outputs, &path_);
}

}  // namespace toonface::daemon
