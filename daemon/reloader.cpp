#include "daemon/reloader.hpp"

#include <spdlog/spdlog.h>
#include <systemd/sd-daemon.h>

#include <chrono>
#include <exception>

#include "daemon/assemble.hpp"
#include "daemon/logging.hpp"

namespace toonface::daemon {

Reloader::Reloader(std::string config_path, PipelineControl& control)
    : config_path_(std::move(config_path)), control_(control) {}

Reloader::~Reloader() {
  {
    std::lock_guard lock(mutex_);
    quitting_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (ready_) discard(*ready_);
}

void Reloader::start(const RunningParts& running) {
  {
    std::lock_guard lock(mutex_);
    running_ = summary_of(running);
  }
  thread_ = std::thread([this] { work(); });
}

void Reloader::request() {
  {
    std::lock_guard lock(mutex_);
    wanted_ = true;
  }
  changed_.notify_all();
}

std::optional<NextParts> Reloader::take() {
  std::lock_guard lock(mutex_);
  std::optional<NextParts> parts = std::move(ready_);
  ready_.reset();
  return parts;
}

void Reloader::finish(const RunningParts* committed) {
  {
    std::lock_guard lock(mutex_);
    if (committed != nullptr) running_ = summary_of(*committed);
    handing_over_ = false;
  }
  changed_.notify_all();
}

Config Reloader::current_config() const {
  std::lock_guard lock(mutex_);
  return running_.config;
}

void Reloader::work() {
  for (;;) {
    bool retry = false;
    {
      std::unique_lock lock(mutex_);
      const auto reload_wanted = [this] { return (wanted_ && !handing_over_) || quitting_; };
      const int retry_ms = running_.config.output.reopen_interval_ms;
      if (!running_.missing_targets.empty() && retry_ms > 0) {
        retry = !changed_.wait_for(lock, std::chrono::milliseconds(retry_ms), reload_wanted);
        if (retry && handing_over_) continue;
      } else {
        changed_.wait(lock, reload_wanted);
      }
      if (quitting_) return;
      if (!retry) wanted_ = false;
    }
    // Nothing thrown leaves this thread: a reload that throws is refused.
    try {
      if (retry)
        retry_missing_outputs();
      else
        reload_once();
    } catch (const std::exception& e) {
      spdlog::error("{}, keeping the current pipeline: {}",
                    retry ? "outputs not tried again" : "reload refused", e.what());
      sd_notify(0, "READY=1");
    }
  }
}

bool Reloader::hand_over(NextParts parts) {
  if (quitting_) {
    discard(parts);
    return false;
  }
  ready_ = std::move(parts);
  handing_over_ = true;
  // Under the lock with ready_: the main thread, which clears the stop
  // after taking the parts, cannot take them before the stop is set.
  control_.stop = true;
  return true;
}

void Reloader::retry_missing_outputs() {
  RunningSummary running;
  {
    std::lock_guard lock(mutex_);
    running = running_;
  }
  // The running config again: what is running is carried over, what is
  // missing is opened anew (and stays missing if it still cannot open).
  auto prepared = prepare_restart(
      running.config, running, [this] { return quitting_.load(); }, FailedOutput::kLeaveOut);
  if (!prepared.ok()) {
    spdlog::debug("outputs not tried again: {}", prepared.error().message);
    return;
  }
  if (prepared.value().missing_targets.size() >= running.missing_targets.size()) {
    discard(prepared.value());
    return;
  }
  std::lock_guard lock(mutex_);
  if (hand_over(std::move(prepared.value())))
    spdlog::info("an output that could not open is ready: restarting the pipeline with it");
}

void Reloader::reload_once() {
  sd_notify(0, "RELOADING=1");
  auto again = load_config(config_path_);
  if (!again.ok()) {
    spdlog::error("reload refused, keeping the running config: {}", again.error().message);
    sd_notify(0, "READY=1");
    return;
  }
  const Config& next = again.value().config;
  for (const auto& note : again.value().adjustments) spdlog::warn("adjusted {}", note);
  RunningSummary running;
  {
    std::lock_guard lock(mutex_);
    running = running_;
  }
  spdlog::debug(
      "reload of {}: input {}, output {}, tracker {}, rig/background {}, log level {} -> {}",
      config_path_, next.input == running.config.input ? "unchanged" : "changed",
      next.output == running.config.output ? "unchanged" : "changed",
      next.tracker == running.config.tracker ? "unchanged" : "changed",
      next.avatar.rig == running.config.avatar.rig &&
              next.avatar.background_rgba == running.config.avatar.background_rgba
          ? "unchanged"
          : "changed",
      running.config.log.level, next.log.level);

  if (!needs_restart(running.config, next)) {
    // The avatar's other settings (the mapper's) and the log level.
    {
      std::lock_guard control_lock(control_.mutex);
      control_.pending_mapper = mapper_settings(next.avatar);
    }
    {
      std::lock_guard lock(mutex_);
      running_.config.avatar = next.avatar;
      running_.config.log = next.log;
    }
    set_log_level(next.log.level);
    spdlog::info("reloaded {}: applied live", config_path_);
    sd_notify(0, "READY=1");
    return;
  }

  auto prepared = prepare_restart(next, running, [this] { return quitting_.load(); });
  if (!prepared.ok()) {
    spdlog::error("reload refused, keeping the current pipeline: {}", prepared.error().message);
    sd_notify(0, "READY=1");
    return;
  }
  std::unique_lock lock(mutex_);
  if (!hand_over(std::move(prepared.value()))) return;
  set_log_level(next.log.level);
  spdlog::info("reloaded {}: restarting the pipeline with the new input, output or tracker",
               config_path_);
}

}  // namespace toonface::daemon
