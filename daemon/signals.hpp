// SIGTERM/SIGINT/SIGHUP/SIGUSR1 handled on one dedicated thread with
// sigwait(), so no code runs in signal context and no other thread is
// interrupted.
//
// `run` steers its pipeline from a SignalWatcher of its own (SIGHUP
// reloads, SIGUSR1 recalibrates). Every other command runs under one
// StopOnSignal (main() makes it): SIGTERM or SIGINT asks the command to
// stop. `replay` stops its pipeline from an OnStop hook (the video is
// finalized); the commands with a loop over frames or images (track-image,
// track-video, render, bench) check stop_requested() between two; each
// then closes what it wrote and returns, and main() exits with
// stop_exit_code(). A command still running kStopGraceMs after the signal
// without an OnStop alive (eval, train: long computations without such a
// loop), or sent a second signal, is ended from the signal thread: the
// PartialOutput files are removed, one line says so, and the process exits
// with the same code.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>

namespace toonface::daemon {

// Blocks the four signals in the calling thread; call from main() before
// any other thread starts, so every thread inherits the mask.
void block_control_signals();

// Owns the waiting thread. on_stop runs for SIGTERM/SIGINT, on_reload for
// SIGHUP, on_recalibrate for SIGUSR1, on_rebuild (the portrait) for SIGUSR2,
// all on the watcher's thread; an empty one ignores its signal. Destroying
// the watcher ends it.
class SignalWatcher {
 public:
  SignalWatcher(std::function<void()> on_stop, std::function<void()> on_reload,
                std::function<void()> on_recalibrate = {}, std::function<void()> on_rebuild = {});
  ~SignalWatcher();
  SignalWatcher(const SignalWatcher&) = delete;
  SignalWatcher& operator=(const SignalWatcher&) = delete;

 private:
  // Set before the destructor's own SIGUSR2, which then ends the thread
  // rather than asking for a rebuild.
  std::atomic<bool> ending_{false};
  std::thread thread_;
};

inline constexpr int kStopGraceMs = 2000;

// The stop of the commands other than run and replay (above). One per
// process, made after block_control_signals(); none together with a
// SignalWatcher (both would wait for the same signals).
class StopOnSignal {
 public:
  StopOnSignal();
  ~StopOnSignal();
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;

 private:
  std::thread thread_;
};

// Whether SIGTERM or SIGINT has asked the command to stop. Any thread.
bool stop_requested();
// "SIGTERM" or "SIGINT", once stop_requested().
std::string stop_signal_name();
// 128 + that signal (130 for SIGINT, 143 for SIGTERM), the shell's code for
// a process a signal ended; kExitFailure's 1 before any signal.
int stop_exit_code();

// While it lives, `hook` runs once on the signal thread when a stop is
// asked (or at once, on the constructing thread, when one already was):
// e.g. setting a pipeline's PipelineControl::stop. One alive also says the
// command stops by itself, however long it takes (a video finalized): the
// grace does not end it. The hook must be quick and must not make or
// destroy an OnStop.
class OnStop {
 public:
  explicit OnStop(std::function<void()> hook);
  ~OnStop();
  OnStop(const OnStop&) = delete;
  OnStop& operator=(const OnStop&) = delete;

 private:
  std::function<void()> hook_;
};

// A file or folder the command is still writing, removed (with what is in
// it) if StopOnSignal ends the process before this is destroyed. Removal on
// a normal return stays the command's business.
class PartialOutput {
 public:
  explicit PartialOutput(std::filesystem::path path);
  ~PartialOutput();
  PartialOutput(const PartialOutput&) = delete;
  PartialOutput& operator=(const PartialOutput&) = delete;

 private:
  std::filesystem::path path_;
};

}  // namespace toonface::daemon
