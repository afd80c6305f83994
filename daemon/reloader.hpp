// The daemon's config reload (SIGHUP), on a thread of its own: the signal
// thread must still see a SIGTERM meanwhile, and the render loop keeps the
// running pipeline's frames going while the parts a restart needs are made
// (a tracker's models take up to a second; daemon/daemon_parts.hpp).
//
//   signal thread   request()
//   reload thread   loads the file; a change the pipeline takes live (the
//                   mapper's settings, the log level) is applied at once;
//                   one that needs new parts gets them made
//                   (prepare_restart), then stops the running pipeline
//                   (PipelineControl::stop) and waits
//   main thread     once the pipeline has stopped: take(), commit_restart()
//                   (or a refusal), finish(), and runs again
//
// A refused reload (a file that does not validate, parts that cannot be
// made) logs one line, "reload refused, ...: WHY", and leaves the running
// pipeline as it was. Requests that come while one is handled are handled
// after it, once.
//
// Outputs that could not open (RunningParts::missing_targets) are tried
// again on this thread every output.reopen_interval_ms, with the running
// config; once one opens, the pipeline restarts with it as for a reload.
#pragma once

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "daemon/config.hpp"
#include "daemon/daemon_parts.hpp"
#include "daemon/pipeline.hpp"

namespace toonface::daemon {

class Reloader {
 public:
  // `control` is the running pipeline's; it outlives the Reloader. Nothing
  // is reloaded before start().
  Reloader(std::string config_path, PipelineControl& control);
  // Stops the reload thread; parts it prepared and nobody took are
  // discarded (their new files removed).
  ~Reloader();
  Reloader(const Reloader&) = delete;
  Reloader& operator=(const Reloader&) = delete;

  // Main thread, once the first parts run: starts the reload thread.
  void start(const RunningParts& running);

  // Any thread (the signal thread): asks for a reload.
  void request();

  // Main thread, the pipeline stopped: the parts a reload made for a
  // restart, if one did. Then finish() must follow.
  std::optional<NextParts> take();
  // Main thread: the parts taken were put in (`committed`, now running) or
  // refused (null). The reload thread goes on.
  void finish(const RunningParts* committed);

  // The config the pipeline runs with, live changes included: what the main
  // thread makes a run's options from. Any thread.
  Config current_config() const;

 private:
  void work();
  void reload_once();
  void retry_missing_outputs();
  // Under mutex_: puts prepared parts up for the main thread and stops the
  // running pipeline; false (the parts discarded) when quitting.
  bool hand_over(NextParts parts);

  const std::string config_path_;
  PipelineControl& control_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  bool wanted_ = false;
  bool handing_over_ = false;
  std::optional<NextParts> ready_;
  RunningSummary running_;
  std::atomic<bool> quitting_{false};
  std::thread thread_;
};

}  // namespace toonface::daemon
