// rig = "portrait" in the daemon: the user's own cartoon, built from the
// first good frontal frames of the running pipeline (docs/portrait.md, "In
// the daemon"). The track thread offers every analysed frame; once enough
// usable ones are in (or collect_s has passed since the first), a worker
// thread matches, composes and loads the portrait and hands the rig over,
// so neither the track thread nor the render loop ever waits for it.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <thread>

#include "avatar/rig.hpp"
#include "common/result.hpp"
#include "daemon/config.hpp"
#include "portrait/compose.hpp"
#include "portrait/face_stats.hpp"
#include "portrait/frame_picker.hpp"
#include "portrait/match.hpp"
#include "portrait/organ_library.hpp"
#include "tracker/face.hpp"

namespace toonface::daemon {

// The tracker's landmarks as the portrait's points.
portrait::FacePoints portrait_points(const tracker::Landmarks& landmarks);

// Frames the tracker is less sure of than this make no portrait.
inline constexpr double kPortraitMinConfidence = 0.5;

// Where `run` keeps the portrait: $STATE_DIRECTORY (systemd's
// StateDirectory=), else $XDG_STATE_HOME/toonface, else
// ~/.local/state/toonface; nullopt with none of them.
std::optional<std::filesystem::path> portrait_state_file();
// The file `run` keeps the portrait in for this config: the state file
// with rig = "portrait" and [avatar.portrait] keep; else empty.
std::string kept_portrait_file(const Config& config);

// The organ library and face statistics a builder matches with: immutable
// once loaded, shared by every builder made from the same files.
struct PortraitModels {
  portrait::OrganLibrary library;
  portrait::FaceStats stats;
};

// The models of `config`'s files, loaded once per process while the files
// stay as they were (same size and modification time): the daemon makes a
// builder at start, at every pipeline restart and to check every reload, and
// loading draws and measures the library's variants (about 0.7 s). The error
// names the file. Any thread.
Result<std::shared_ptr<const PortraitModels>> shared_portrait_models(const PortraitConfig& config);

class PortraitBuilder {
 public:
  // Called on the builder's worker thread with each portrait built.
  using Deliver = std::function<void(avatar::Rig)>;

  // Takes the organ library and the face statistics (shared_portrait_models)
  // and checks the
  // config's organ and colour choices against them: the error names the
  // file or the config key. `keep_file` (empty: none) is written with every
  // portrait built. Any thread.
  static Result<std::unique_ptr<PortraitBuilder>> create(const PortraitConfig& config,
                                                         const std::string& origin,
                                                         std::string keep_file, Deliver deliver);
  ~PortraitBuilder();  // waits for a portrait being built
  PortraitBuilder(const PortraitBuilder&) = delete;
  PortraitBuilder& operator=(const PortraitBuilder&) = delete;

  // Track thread. Takes the frame as a candidate when it shows a usable
  // face; starts the build once there are enough. Never waits: a copy of
  // the frame at most (the best one so far). Requires `bgr` CV_8UC3, the
  // landmarks of `state` in its pixels.
  void offer(const cv::Mat& bgr, const tracker::FaceState& state);

  // Any thread: start over with the next frames (SIGUSR2; a kept portrait
  // shown meanwhile stays until the new one is made).
  void rebuild();

  // Starts done: the pipeline began with a kept portrait.
  void mark_done() { phase_ = Phase::kDone; }

  // The portraits delivered so far (tests, logs).
  int built() const { return built_.load(); }

 private:
  enum class Phase { kCollecting, kBuilding, kDone };
  PortraitBuilder(const PortraitConfig& config, std::shared_ptr<const PortraitModels> models,
                  std::string keep_file, Deliver deliver);
  void build(portrait::FramePicker::Picked picked, std::size_t usable);

  const PortraitConfig config_;
  const std::shared_ptr<const PortraitModels> models_;
  const std::string keep_file_;
  const Deliver deliver_;
  // Track thread only.
  portrait::FramePicker picker_;
  std::optional<std::int64_t> first_usable_us_;
  std::atomic<Phase> phase_{Phase::kCollecting};
  std::atomic<bool> rebuild_asked_{false};
  std::atomic<int> built_{0};
  std::jthread worker_;  // last: joined before the members above go
};

}  // namespace toonface::daemon
