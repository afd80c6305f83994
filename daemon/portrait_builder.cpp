#include "daemon/portrait_builder.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdlib>
#include <mutex>

#include "common/file_write.hpp"
#include "portrait/portrait.hpp"

namespace toonface::daemon {

namespace fs = std::filesystem;

portrait::FacePoints portrait_points(const tracker::Landmarks& landmarks) {
  portrait::FacePoints points;
  for (int i = 0; i < portrait::kFacePointCount; ++i)
    points[i] = {landmarks.points_px[i].x, landmarks.points_px[i].y};
  return points;
}

std::optional<fs::path> portrait_state_file() {
  const auto in = [](const fs::path& dir) { return dir / "portrait.json"; };
  if (const char* d = std::getenv("STATE_DIRECTORY"); d && *d) return in(d);
  if (const char* d = std::getenv("XDG_STATE_HOME"); d && *d) return in(fs::path(d) / "toonface");
  if (const char* d = std::getenv("HOME"); d && *d)
    return in(fs::path(d) / ".local" / "state" / "toonface");
  return std::nullopt;
}

std::string kept_portrait_file(const Config& config) {
  if (!config.avatar.is_portrait() || !config.avatar.portrait.keep) return {};
  const auto file = portrait_state_file();
  return file ? file->string() : std::string{};
}

Result<std::shared_ptr<const PortraitModels>> shared_portrait_models(const PortraitConfig& config) {
  // What a file was when loaded: a changed file is loaded again.
  struct Stamp {
    std::string path;
    std::uintmax_t size = 0;
    fs::file_time_type modified;
    bool operator==(const Stamp&) const = default;
  };
  const auto stamp = [](const std::string& path) {
    std::error_code ec;
    Stamp s{path, fs::file_size(path, ec), {}};
    s.modified = fs::last_write_time(path, ec);
    return s;
  };
  static std::mutex mutex;
  static std::pair<Stamp, Stamp> loaded_from;
  static std::shared_ptr<const PortraitModels> loaded;
  const std::pair<Stamp, Stamp> now{stamp(config.library_path), stamp(config.stats_path)};
  std::lock_guard lock(mutex);
  if (loaded && loaded_from == now) return loaded;
  auto library = portrait::load_organ_library(config.library_path);
  if (!library.ok()) return library.error();
  auto stats = portrait::load_face_stats(config.stats_path);
  if (!stats.ok()) return stats.error();
  loaded = std::make_shared<const PortraitModels>(
      PortraitModels{std::move(library).value(), std::move(stats).value()});
  loaded_from = now;
  return loaded;
}

Result<std::unique_ptr<PortraitBuilder>> PortraitBuilder::create(const PortraitConfig& config,
                                                                 const std::string& origin,
                                                                 std::string keep_file,
                                                                 Deliver deliver) {
  auto models = shared_portrait_models(config);
  if (!models.ok()) return models.error();
  const portrait::OrganLibrary& library = models.value()->library;
  if (auto s = portrait::check_overrides(library, config.organs); !s.ok())
    return Error{origin + ": avatar.portrait: " + s.error().message};
  if (auto s = portrait::check_colours(library, config.colours); !s.ok())
    return Error{origin + ": avatar.portrait: " + s.error().message};
  return std::unique_ptr<PortraitBuilder>(new PortraitBuilder(
      config, std::move(models).value(), std::move(keep_file), std::move(deliver)));
}

PortraitBuilder::PortraitBuilder(const PortraitConfig& config,
                                 std::shared_ptr<const PortraitModels> models,
                                 std::string keep_file, Deliver deliver)
    : config_(config),
      models_(std::move(models)),
      keep_file_(std::move(keep_file)),
      deliver_(std::move(deliver)) {}

PortraitBuilder::~PortraitBuilder() = default;

void PortraitBuilder::rebuild() {
  rebuild_asked_ = true;
}

void PortraitBuilder::offer(const cv::Mat& bgr, const tracker::FaceState& state) {
  if (rebuild_asked_.load() && phase_.load() != Phase::kBuilding) {
    rebuild_asked_ = false;
    picker_ = portrait::FramePicker{};
    first_usable_us_.reset();
    phase_ = Phase::kCollecting;
    spdlog::info("portrait: rebuilding it from the next frontal frames");
  }
  if (phase_.load() != Phase::kCollecting) return;
  if (!state.tracked || state.confidence < kPortraitMinConfidence) return;
  if (picker_.offer(portrait_points(state.face.landmarks), bgr)) return;  // not usable
  if (!first_usable_us_) first_usable_us_ = state.capture_time_us;
  const double collected_s = static_cast<double>(state.capture_time_us - *first_usable_us_) * 1e-6;
  // Three times the frames averaged: the best third of them is what the
  // shape is made of, the rest were less frontal or blinking.
  const std::size_t enough = 3 * static_cast<std::size_t>(config_.frames);
  if (picker_.usable() < enough && collected_s < config_.collect_s) return;
  auto picked = picker_.pick(static_cast<std::size_t>(config_.frames));
  phase_ = Phase::kBuilding;
  if (worker_.joinable()) worker_.join();  // the previous build, long finished
  worker_ = std::jthread([this, p = std::move(*picked), usable = picker_.usable()]() mutable {
    build(std::move(p), usable);
  });
}

void PortraitBuilder::build(portrait::FramePicker::Picked picked, std::size_t usable) {
  const auto start = std::chrono::steady_clock::now();
  // No exception leaves the worker: a failure is said once and the rig
  // shown stays (a rebuild tries again).
  try {
    const portrait::Portrait made =
        portrait::make_portrait(models_->library, models_->stats, picked.shape, picked.bgr,
                                picked.colour_face, config_.organs, config_.colours, "portrait");
    const std::string text = made.rig.dump(1) + "\n";
    auto rig = avatar::parse_rig(text, "the built portrait");
    if (!rig.ok()) {
      spdlog::error("portrait: {}; the rig shown stays", rig.error().message);
      phase_ = Phase::kDone;
      return;
    }
    std::string summary;
    for (const auto& c : made.choices)
      summary += (summary.empty() ? "" : ", ") + c.organ_class + "=" + c.variant;
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    spdlog::info("portrait: made from {} frontal frames (of {} usable) in {:.0f} ms: {}",
                 picked.averaged, usable, ms, summary);
    if (!keep_file_.empty()) {
      std::error_code ec;
      fs::create_directories(fs::path(keep_file_).parent_path(), ec);
      // Landmarks-derived (a likeness): owner-only, as the track logs.
      if (auto s = write_file_replacing(keep_file_, text, "the portrait", 0600); !s.ok())
        spdlog::warn("portrait: {} (it is not kept for the next start)", s.error().message);
      else
        spdlog::info("portrait: kept in {}", keep_file_);
    }
    ++built_;
    deliver_(std::move(rig).value());
  } catch (const std::exception& e) {
    spdlog::error("portrait: building it failed ({}); the rig shown stays", e.what());
  }
  phase_ = Phase::kDone;
}

}  // namespace toonface::daemon
