// SIGTERM/SIGINT/SIGHUP/SIGUSR1 handled on one dedicated thread with
// sigwait(), so no code runs in signal context and no other thread is
// interrupted.
#pragma once

#include <functional>
#include <thread>

namespace toonface::daemon {

// Blocks the four signals in the calling thread; call from main() before
// any other thread starts, so every thread inherits the mask.
void block_control_signals();

// Owns the waiting thread. on_stop runs for SIGTERM/SIGINT, on_reload for
// SIGHUP, on_recalibrate for SIGUSR1, all on the watcher's thread; an empty
// one ignores its signal. Destroying the watcher ends it.
class SignalWatcher {
 public:
  SignalWatcher(std::function<void()> on_stop, std::function<void()> on_reload,
                std::function<void()> on_recalibrate = {});
  ~SignalWatcher();
  SignalWatcher(const SignalWatcher&) = delete;
  SignalWatcher& operator=(const SignalWatcher&) = delete;

 private:
  std::thread thread_;
};

}  // namespace toonface::daemon
