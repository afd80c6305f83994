#include "daemon/signals.hpp"

#include <pthread.h>
#include <signal.h>

#include "common/check.hpp"

namespace toonface::daemon {
namespace {

// SIGUSR2 is ours alone: the destructor sends it to end the waiting thread.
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

}  // namespace

void block_control_signals() {
  const sigset_t set = control_set();
  TOONFACE_CHECK(pthread_sigmask(SIG_BLOCK, &set, nullptr) == 0, "pthread_sigmask failed");
}

SignalWatcher::SignalWatcher(std::function<void()> on_stop, std::function<void()> on_reload,
                             std::function<void()> on_recalibrate) {
  thread_ = std::thread([on_stop = std::move(on_stop), on_reload = std::move(on_reload),
                         on_recalibrate = std::move(on_recalibrate)] {
    const sigset_t set = control_set();
    for (;;) {
      int signal_number = 0;
      if (sigwait(&set, &signal_number) != 0) continue;
      if (signal_number == SIGUSR2) return;
      if (signal_number == SIGHUP) {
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
  pthread_kill(thread_.native_handle(), SIGUSR2);
  thread_.join();
}

}  // namespace toonface::daemon
