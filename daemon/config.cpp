#include "daemon/config.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

#include "common/file_read.hpp"
#include "daemon/io/sink.hpp"
#include "daemon/toml_guard.hpp"
#include "portrait/colours.hpp"

namespace toonface::daemon {
namespace {

namespace fs = std::filesystem;

// Reads typed values out of one TOML table, remembering the first problem so
// each key is one line at the call site.
class TableReader {
 public:
  TableReader(const toml::table* table, std::string section, const std::string& origin)
      : table_(table), section_(std::move(section)), origin_(origin) {}

  // The value at `key`, or `fallback` when the key is absent or has the wrong
  // type (the first such problem is remembered for error()).
  template <typename T>
  T get(const char* key, T fallback) {
    seen_.insert(key);
    if (table_ == nullptr || failed()) return fallback;
    const toml::node* node = table_->get(key);
    if (node == nullptr) return fallback;
    if constexpr (std::is_same_v<T, bool>) {
      if (auto v = node->value_exact<bool>()) return *v;
      fail(key, "expected true or false");
    } else if constexpr (std::is_integral_v<T>) {
      if (auto v = node->value_exact<std::int64_t>()) {
        // Narrowed only when it fits: 4294967936 must not become 640.
        if (std::in_range<T>(*v)) return static_cast<T>(*v);
        fail(key, "out of range");
        return fallback;
      }
      fail(key, "expected an integer");
    } else if constexpr (std::is_floating_point_v<T>) {
      if (auto v = node->value<double>()) return *v;
      fail(key, "expected a number");
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (auto v = node->value_exact<std::string>()) return *v;
      fail(key, "expected a string");
    } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
      const toml::array* array = node->as_array();
      std::vector<std::string> values;
      for (std::size_t i = 0; array != nullptr && i < array->size(); ++i) {
        auto v = (*array)[i].value_exact<std::string>();
        if (!v) break;
        values.push_back(*v);
      }
      if (array != nullptr && values.size() == array->size()) return values;
      fail(key, "expected an array of strings");
    } else if constexpr (std::is_same_v<T, std::array<int, 4>>) {
      const toml::array* array = node->as_array();
      T values{};
      std::size_t n = 0;
      for (; array != nullptr && array->size() == 4 && n < 4; ++n) {
        auto v = (*array)[n].value_exact<std::int64_t>();
        if (!v) break;
        // Range-checked here, not narrowed: 4294967344 must not become 48.
        if (!(*v >= 0 && *v <= 255)) {
          fail(key, "components must be 0..255 (got " + std::to_string(*v) + ")");
          return fallback;
        }
        values[n] = static_cast<int>(*v);
      }
      if (n == 4) return values;
      fail(key, "expected four integers [r, g, b, a]");
    }
    return fallback;
  }

  // The sub-table at `key` ([section.key] or an inline table), or nullptr
  // when absent or not a table (the latter remembered for error()).
  const toml::table* table(const char* key) {
    seen_.insert(key);
    if (table_ == nullptr || failed()) return nullptr;
    const toml::node* node = table_->get(key);
    if (node == nullptr) return nullptr;
    if (const toml::table* t = node->as_table()) return t;
    fail(key, "expected a table");
    return nullptr;
  }

  // Unknown keys are errors: a typo must not silently fall back to a default.
  void reject_unknown() {
    if (table_ == nullptr || failed()) return;
    for (const auto& [key, node] : *table_) {
      if (!seen_.contains(std::string(key.str())))
        return fail(std::string(key.str()).c_str(), "unknown key");
    }
  }

  bool failed() const { return !error_.empty(); }
  const std::string& error() const { return error_; }

 private:
  void fail(const char* key, const std::string& problem) {
    if (!error_.empty()) return;
    error_ = origin_ + ": " + section_ + "." + key + ": " + problem;
  }

  const toml::table* table_;
  std::string section_;
  const std::string& origin_;
  std::set<std::string> seen_;
  std::string error_;
};

std::string resolve(const std::string& path, const std::string& base_dir) {
  if (path.empty() || base_dir.empty()) return path;
  fs::path p(path);
  // Any URL stays as written, so an unknown scheme is reported as given.
  if (p.is_absolute() || path.starts_with("v4l2:") || path.find("://") != std::string::npos)
    return path;
  return (fs::path(base_dir) / p).lexically_normal().string();
}

std::string key_error(const std::string& origin, const std::string& key,
                      const std::string& problem) {
  return origin + ": " + key + ": " + problem;
}

// The [avatar.map] channels with their names, and whether they are angles
// (whose keys carry _deg).
struct NamedChannel {
  const char* name;
  bool angle;
  ChannelConfig* channel;
};

std::array<NamedChannel, 7> channels_of(AvatarMapConfig& map) {
  return {{{"yaw", true, &map.yaw},
           {"pitch", true, &map.pitch},
           {"roll", true, &map.roll},
           {"smile", false, &map.smile},
           {"eye_open", false, &map.eye_open},
           {"brow", false, &map.brow},
           {"mouth_open", false, &map.mouth_open}}};
}

std::optional<Error> check_avatar_map(AvatarMapConfig map, const std::string& origin) {
  for (const auto& [name, angle, c] : channels_of(map)) {
    const std::string prefix = std::string("avatar.map.") + name + ".";
    const std::string unit = angle ? "_deg" : "";
    const double range = angle ? 90 : 1;
    auto bad = [&](const std::string& key, const std::string& problem) {
      return Error{key_error(origin, prefix + key, problem)};
    };
    // Negated comparisons so NaN fails too.
    if (!(c->gain > 0 && c->gain <= 10)) return bad("gain", "must be in (0, 10]");
    if (!(c->curve >= 0.2 && c->curve <= 5)) return bad("curve", "must be in [0.2, 5]");
    const double max_dead_zone = angle ? 30 : 0.9;
    if (!(c->dead_zone >= 0 && c->dead_zone <= max_dead_zone))
      return bad("dead_zone" + unit, angle ? "must be 0..30 degrees" : "must be 0..0.9");
    const std::string bounds = angle ? "must be -90..90 degrees" : "must be -1..1";
    if (!(c->min >= -range && c->min <= range)) return bad("min" + unit, bounds);
    if (!(c->max >= -range && c->max <= range)) return bad("max" + unit, bounds);
    if (!(c->min < c->max)) return bad("min" + unit, "must be less than max" + unit);
  }
  return std::nullopt;
}

// [avatar.map] (a table of channel tables) over `map`'s values; absent keys
// keep them. Ranges are checked later, by validate_config.
Result<AvatarMapConfig> read_avatar_map(const toml::table* table, const std::string& origin,
                                        AvatarMapConfig map) {
  TableReader r(table, "avatar.map", origin);
  for (const auto& [name, angle, c] : channels_of(map)) {
    TableReader channel(r.table(name), std::string("avatar.map.") + name, origin);
    if (r.failed()) return Error{r.error()};
    c->gain = channel.get("gain", c->gain);
    c->curve = channel.get("curve", c->curve);
    c->dead_zone = channel.get(angle ? "dead_zone_deg" : "dead_zone", c->dead_zone);
    c->min = channel.get(angle ? "min_deg" : "min", c->min);
    c->max = channel.get(angle ? "max_deg" : "max", c->max);
    channel.reject_unknown();
    if (channel.failed()) return Error{channel.error()};
  }
  r.reject_unknown();
  if (r.failed()) return Error{r.error()};
  return map;
}

// [avatar.portrait] over `portrait`'s values: frames, collect_s, keep, and
// any other key an organ class (a variant name or "auto") or, ending in
// "_colour", a palette key (a colour). The names are the organ library's,
// checked against it when the pipeline is built.
Result<PortraitConfig> read_portrait(const toml::table* table, const std::string& origin,
                                     PortraitConfig portrait) {
  if (table == nullptr) return portrait;
  TableReader r(table, "avatar.portrait", origin);
  portrait.frames = r.get("frames", portrait.frames);
  portrait.collect_s = r.get("collect_s", portrait.collect_s);
  portrait.keep = r.get("keep", portrait.keep);
  if (r.failed()) return Error{r.error()};
  constexpr std::string_view kColour = "_colour";
  for (const auto& [key_node, node] : *table) {
    const std::string key(key_node.str());
    if (key == "frames" || key == "collect_s" || key == "keep") continue;
    const std::optional<std::string> value = node.value_exact<std::string>();
    if (!value)
      return Error{key_error(origin, "avatar.portrait." + key,
                             "expected a string (a variant, \"auto\" or \"#rrggbb\")")};
    if (key.size() > kColour.size() && key.ends_with(kColour))
      portrait.colours[key.substr(0, key.size() - kColour.size())] = *value;
    else
      portrait.organs[key] = *value;
  }
  return portrait;
}

// Why the file at `path` cannot be read: "PATH: no such file", or that it is
// a folder, a FIFO or a device, or too big (common/file_read.hpp). Never an
// exception, since a reload validates on the signal thread.
std::optional<std::string> unreadable_file(const std::string& path, std::uintmax_t max_bytes,
                                           std::string_view what) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return path + ": " + (ec ? ec.message() : "no such file");
  if (Status file = check_regular_file(path, max_bytes, what); !file.ok())
    return file.error().message;
  return std::nullopt;
}

std::optional<Error> check_portrait(const PortraitConfig& portrait, const std::string& origin) {
  if (!(portrait.frames >= 1 && portrait.frames <= 50))
    return Error{key_error(origin, "avatar.portrait.frames", "must be 1..50")};
  if (!(portrait.collect_s >= 0.5 && portrait.collect_s <= 60))
    return Error{key_error(origin, "avatar.portrait.collect_s", "must be 0.5..60 seconds")};
  for (const auto& [key, value] : portrait.colours) {
    if (!portrait::is_hex_colour(value))
      return Error{key_error(origin, "avatar.portrait." + key + "_colour",
                             "expected \"#rrggbb\" (got \"" + value + "\")")};
  }
  for (const auto& [key, value] : portrait.organs) {
    if (value.empty())
      return Error{key_error(origin, "avatar.portrait." + key, "must not be empty (or \"auto\")")};
  }
  for (const auto& [key, path] : {std::pair{"the organ library", portrait.library_path},
                                  {"the face statistics", portrait.stats_path}}) {
    if (auto bad = unreadable_file(path, kMaxJsonModelBytes, "portrait model"))
      return Error{key_error(origin, "avatar.rig", std::string(key) + ": " + *bad)};
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::string> build_tree_source_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return std::nullopt;
  const fs::path build = fs::weakly_canonical(TOONFACE_BUILD_DIR, ec);
  if (ec) return std::nullopt;
  // The kernel gives /proc/self/exe with symlinks resolved, so a prefix match
  // on the canonical build folder takes in build/daemon/, build/tests/ and
  // build/bench/ and nothing else.
  if (std::mismatch(build.begin(), build.end(), exe.begin(), exe.end()).first != build.end())
    return std::nullopt;
  return std::string(TOONFACE_SOURCE_DIR);
}

std::string rig_file(const std::string& setting) {
  if (setting.find('/') != std::string::npos || setting.ends_with(".json") ||
      setting.ends_with(".vdfes"))
    return setting;
  const fs::path rigs = fs::path(default_models_dir()) / "rigs";
  const fs::path flat = rigs / (setting + ".json"), premium = rigs / (setting + ".vdfes");
  std::error_code ec;
  if (!fs::exists(flat, ec) && fs::exists(premium, ec)) return premium.string();
  return flat.string();
}

std::string default_models_dir() {
  if (const char* env = std::getenv("TOONFACE_MODELS"); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  // Found from the executable, not from the prefix it was configured with, so
  // a prefix given at install time (cmake --install --prefix, DESTDIR) or a
  // moved one works. Checked before the build tree so that a prefix inside
  // the build folder uses what was installed there.
  const fs::path installed =
      ec ? fs::path(TOONFACE_INSTALLED_MODELS_DIR)
         : (exe.parent_path() / TOONFACE_MODELS_FROM_BINDIR).lexically_normal();
  if (fs::is_directory(installed, ec)) return installed.string();
  if (auto source = build_tree_source_dir()) return (fs::path(*source) / "models").string();
  // Not there either: name the installed folder in the error that follows.
  return installed.string();
}

std::string default_data_dir() {
  if (const char* env = std::getenv("TOONFACE_DATA"); env != nullptr && *env != '\0') return env;
  if (auto source = build_tree_source_dir())
    return (fs::path(*source) / ".." / "shared" / "data").lexically_normal().string();
  return {};
}

Config default_config() {
  Config config;
  config.tracker.shape_model_path = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
  config.tracker.pose_model_path =
      (fs::path(default_models_dir()) / "pose_geometric.json").string();
  config.tracker.smile_model_path = (fs::path(default_models_dir()) / "smile_svm.json").string();
  config.tracker.emotion_model_path =
      (fs::path(default_models_dir()) / "emotion_svm.json").string();
  config.tracker.pdm_model_path = (fs::path(default_models_dir()) / "pdm_68.json").string();
  config.tracker.face3d_model_path = (fs::path(default_models_dir()) / "face3d_68.json").string();
  config.tracker.box_mapping_path = (fs::path(default_models_dir()) / "box_mapping.json").string();
  config.avatar.portrait.library_path =
      (fs::path(default_models_dir()) / "portrait" / "organs.json").string();
  config.avatar.portrait.stats_path =
      (fs::path(default_models_dir()) / "portrait" / "face_stats.json").string();
  return config;
}

Result<LoadedConfig> validate_config(Config config, const std::string& origin) {
  LoadedConfig loaded;
  // Encoders and browsers want even sizes: round down and say so.
  auto even = [&](const char* key, int value) {
    if (value % 2 == 0) return value;
    loaded.adjustments.push_back(std::string(key) + ": " + std::to_string(value) + " -> " +
                                 std::to_string(value - 1) + " (video sizes must be even)");
    return value - 1;
  };

  InputConfig& in = config.input;
  if (in.source.empty()) return Error{key_error(origin, "input.source", "must not be empty")};
  if (in.width_px < 16 || in.width_px > 4096 || in.height_px < 16 || in.height_px > 4096)
    return Error{key_error(origin, "input.width/height", "must be 16..4096")};
  if (!(in.fps > 0 && in.fps <= 240))
    return Error{key_error(origin, "input.fps", "must be in (0, 240]")};
  if (in.timeout_ms < 100 || in.timeout_ms > 60000)
    return Error{key_error(origin, "input.timeout_ms", "must be 100..60000")};
  if (in.reopen_interval_ms < 10 || in.reopen_interval_ms > 60000)
    return Error{key_error(origin, "input.reopen_interval_ms", "must be 10..60000")};

  OutputConfig& out = config.output;
  if (out.width_px < 16 || out.width_px > 1920)
    return Error{key_error(origin, "output.width", "must be 16..1920")};
  if (out.height_px < 16 || out.height_px > 1080)
    return Error{key_error(origin, "output.height", "must be 16..1080")};
  out.width_px = even("output.width", out.width_px);
  out.height_px = even("output.height", out.height_px);
  if (out.fps < 1 || out.fps > 120) return Error{key_error(origin, "output.fps", "must be 1..120")};
  if (out.targets.empty())
    return Error{key_error(origin, "output.targets", "needs at least one output URL")};
  for (std::size_t i = 0; i < out.targets.size(); ++i) {
    const std::string& target = out.targets[i];
    if (auto spec = io::parse_output_url(target); !spec.ok())
      return Error{key_error(origin, "output.targets", spec.error().message)};
    if (target.starts_with("rtp://") && out.sdp_path.empty())
      return Error{key_error(origin, "output.sdp", "required for the rtp:// target " + target)};
    // Two sinks on one file or device would write over each other; an
    // output on the input would destroy it.
    if (std::find(out.targets.begin(), out.targets.begin() + static_cast<std::ptrdiff_t>(i),
                  target) != out.targets.begin() + static_cast<std::ptrdiff_t>(i))
      return Error{key_error(origin, "output.targets", target + " is given twice")};
    if (target == in.source)
      return Error{key_error(origin, "output.targets", target + " is also the input")};
  }
  if (out.bitrate_kbps < 100 || out.bitrate_kbps > 50000)
    return Error{key_error(origin, "output.bitrate_kbps", "must be 100..50000")};
  if (out.reopen_interval_ms != 0 &&
      (out.reopen_interval_ms < 100 || out.reopen_interval_ms > 600000))
    return Error{key_error(origin, "output.reopen_interval_ms", "must be 0 or 100..600000")};
  if (out.v4l2_format != "yuyv" && out.v4l2_format != "i420")
    return Error{key_error(origin, "output.v4l2_format", "must be \"yuyv\" or \"i420\"")};

  TrackerConfig& tr = config.tracker;
  if (!(tr.min_face_px >= 20 && tr.min_face_px <= 2000))
    return Error{key_error(origin, "tracker.min_face_px", "must be 20..2000")};
  if (tr.deprecated_detect_scale) {
    loaded.adjustments.push_back(
        "tracker.detect_scale: no longer used (ignored); faces are searched down to "
        "tracker.min_face_px = " +
        std::to_string(static_cast<int>(tr.min_face_px)) + " px at any frame size");
    tr.deprecated_detect_scale.reset();
  }
  if (tr.pose_estimator != "pnp" && tr.pose_estimator != "geometric")
    return Error{key_error(origin, "tracker.pose_estimator", "must be \"pnp\" or \"geometric\"")};
  for (const auto& [key, value] : {std::pair{"tracker.rigid_min_cutoff_hz", tr.rigid_min_cutoff_hz},
                                   {"tracker.shape_min_cutoff_hz", tr.shape_min_cutoff_hz},
                                   {"tracker.rigid_beta", tr.rigid_beta},
                                   {"tracker.shape_beta", tr.shape_beta}}) {
    if (!(value >= 0 && value <= 100)) return Error{key_error(origin, key, "must be in [0, 100]")};
  }
  if (!(tr.min_confidence >= 0 && tr.min_confidence < 1))
    return Error{key_error(origin, "tracker.min_confidence", "must be in [0, 1)")};
  if (tr.neutral_pose_frames < 0 || tr.neutral_pose_frames > 10000)
    return Error{key_error(origin, "tracker.neutral_pose_frames", "must be 0..10000")};
  struct ModelFile {
    const char* key;
    const std::string& path;
    std::uintmax_t max_bytes;
  };
  for (const auto& [key, path, max_bytes] :
       {ModelFile{"tracker.shape_model", tr.shape_model_path, kMaxDlibModelBytes},
        {"tracker.pose_model", tr.pose_model_path, kMaxJsonModelBytes},
        {"tracker.smile_model", tr.smile_model_path, kMaxJsonModelBytes},
        {"tracker.emotion_model", tr.emotion_model_path, kMaxJsonModelBytes},
        {"tracker.pdm_model", tr.pdm_model_path, kMaxJsonModelBytes},
        {"tracker.face3d_model", tr.face3d_model_path, kMaxJsonModelBytes},
        {"tracker.box_mapping", tr.box_mapping_path, kMaxJsonModelBytes}}) {
    if (path.empty()) return Error{key_error(origin, key, "must not be empty")};
    if (auto bad = unreadable_file(path, max_bytes, "model file"))
      return Error{key_error(origin, key, *bad)};
  }

  AvatarConfig& av = config.avatar;
  for (int c : av.background_rgba) {
    if (c < 0 || c > 255)
      return Error{key_error(origin, "avatar.background", "components must be 0..255")};
  }
  for (const auto& [key, value] : {std::pair{"avatar.lost_ease_s", av.lost_ease_s},
                                   {"avatar.found_ease_s", av.found_ease_s},
                                   {"avatar.follow_s", av.follow_s},
                                   {"avatar.calibrate_s", av.calibrate_s},
                                   {"avatar.breath_period_s", av.breath_period_s}}) {
    if (!(value >= 0 && value <= 10)) return Error{key_error(origin, key, "must be 0..10 seconds")};
  }
  if (!(av.expression_min_cutoff_hz >= 0 && av.expression_min_cutoff_hz <= 100))
    return Error{key_error(origin, "avatar.expression_min_cutoff_hz", "must be 0..100 (0: off)")};
  if (!(av.expression_beta >= 0 && av.expression_beta <= 1000))
    return Error{key_error(origin, "avatar.expression_beta", "must be 0..1000")};
  if (auto bad = check_avatar_map(av.map, origin)) return *bad;

  // A bare name is one of the shipped rigs.
  if (av.is_portrait()) {
    if (auto bad = check_portrait(av.portrait, origin)) return *bad;
  } else {
    av.rig = rig_file(av.rig);
    if (auto bad = unreadable_file(av.rig, kMaxRigBytes, "rig file"))
      return Error{key_error(origin, "avatar.rig", *bad)};
  }

  static const std::set<std::string> levels = {"trace", "debug", "info", "warn", "error"};
  if (!levels.contains(config.log.level))
    return Error{key_error(origin, "log.level", "must be one of trace, debug, info, warn, error")};

  loaded.config = std::move(config);
  return loaded;
}

Result<LoadedConfig> parse_config(const std::string& toml_text, const std::string& origin,
                                  const std::string& base_dir) {
  if (const auto hazard = find_toml_hazard(toml_text)) {
    return Error{origin + ":" + std::to_string(hazard->line) + ":" +
                 std::to_string(hazard->column) + ": " + hazard->problem};
  }
  toml::table root;
  try {
    root = toml::parse(toml_text, origin);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    std::ostringstream message;
    message << origin << ":" << where.line << ":" << where.column << ": " << e.description();
    return Error{message.str()};
  }

  Config config = default_config();
  static const std::set<std::string> sections = {"input", "output", "tracker", "avatar", "log"};
  for (const auto& [key, node] : root) {
    const std::string name(key.str());
    if (!sections.contains(name)) return Error{origin + ": " + name + ": unknown section"};
    if (!node.is_table()) return Error{origin + ": " + name + ": expected a table [" + name + "]"};
  }

  auto section = [&](const char* name) { return root[name].as_table(); };
  {
    TableReader r(section("input"), "input", origin);
    config.input.source = r.get("source", config.input.source);
    config.input.width_px = r.get("width", config.input.width_px);
    config.input.height_px = r.get("height", config.input.height_px);
    config.input.fps = r.get("fps", config.input.fps);
    config.input.loop = r.get("loop", config.input.loop);
    config.input.realtime = r.get("realtime", config.input.realtime);
    config.input.timeout_ms = r.get("timeout_ms", config.input.timeout_ms);
    config.input.reopen_interval_ms = r.get("reopen_interval_ms", config.input.reopen_interval_ms);
    r.reject_unknown();
    if (r.failed()) return Error{r.error()};
  }
  {
    TableReader r(section("output"), "output", origin);
    config.output.width_px = r.get("width", config.output.width_px);
    config.output.height_px = r.get("height", config.output.height_px);
    config.output.fps = r.get("fps", config.output.fps);
    config.output.targets = r.get("targets", config.output.targets);
    config.output.sdp_path = r.get("sdp", config.output.sdp_path);
    config.output.bitrate_kbps = r.get("bitrate_kbps", config.output.bitrate_kbps);
    config.output.v4l2_format = r.get("v4l2_format", config.output.v4l2_format);
    config.output.reopen_interval_ms =
        r.get("reopen_interval_ms", config.output.reopen_interval_ms);
    r.reject_unknown();
    if (r.failed()) return Error{r.error()};
  }
  {
    TableReader r(section("tracker"), "tracker", origin);
    config.tracker.shape_model_path = r.get("shape_model", config.tracker.shape_model_path);
    config.tracker.pose_model_path = r.get("pose_model", config.tracker.pose_model_path);
    config.tracker.min_face_px = r.get("min_face_px", config.tracker.min_face_px);
    if (const double old = r.get("detect_scale", -1.0); old != -1.0)
      config.tracker.deprecated_detect_scale = old;
    TrackerConfig& t = config.tracker;
    t.smile_model_path = r.get("smile_model", t.smile_model_path);
    t.emotion_model_path = r.get("emotion_model", t.emotion_model_path);
    t.pdm_model_path = r.get("pdm_model", t.pdm_model_path);
    t.face3d_model_path = r.get("face3d_model", t.face3d_model_path);
    t.box_mapping_path = r.get("box_mapping", t.box_mapping_path);
    t.pose_estimator = r.get("pose_estimator", t.pose_estimator);
    t.rigid_min_cutoff_hz = r.get("rigid_min_cutoff_hz", t.rigid_min_cutoff_hz);
    t.rigid_beta = r.get("rigid_beta", t.rigid_beta);
    t.shape_min_cutoff_hz = r.get("shape_min_cutoff_hz", t.shape_min_cutoff_hz);
    t.shape_beta = r.get("shape_beta", t.shape_beta);
    t.min_confidence = r.get("min_confidence", t.min_confidence);
    t.neutral_pose_frames = r.get("neutral_pose_frames", t.neutral_pose_frames);
    r.reject_unknown();
    if (r.failed()) return Error{r.error()};
  }
  {
    TableReader r(section("avatar"), "avatar", origin);
    config.avatar.background_rgba = r.get("background", config.avatar.background_rgba);
    config.avatar.lost_ease_s = r.get("lost_ease_s", config.avatar.lost_ease_s);
    config.avatar.found_ease_s = r.get("found_ease_s", config.avatar.found_ease_s);
    config.avatar.follow_s = r.get("follow_s", config.avatar.follow_s);
    config.avatar.rig = r.get("rig", config.avatar.rig);
    config.avatar.calibrate_s = r.get("calibrate_s", config.avatar.calibrate_s);
    config.avatar.auto_blink = r.get("auto_blink", config.avatar.auto_blink);
    config.avatar.breath_period_s = r.get("breath_period_s", config.avatar.breath_period_s);
    config.avatar.expression_min_cutoff_hz =
        r.get("expression_min_cutoff_hz", config.avatar.expression_min_cutoff_hz);
    config.avatar.expression_beta = r.get("expression_beta", config.avatar.expression_beta);
    const toml::table* map = r.table("map");
    const toml::table* portrait = r.table("portrait");
    if (r.failed()) return Error{r.error()};
    auto map_config = read_avatar_map(map, origin, config.avatar.map);
    if (!map_config.ok()) return map_config.error();
    config.avatar.map = map_config.value();
    auto portrait_config = read_portrait(portrait, origin, config.avatar.portrait);
    if (!portrait_config.ok()) return portrait_config.error();
    config.avatar.portrait = portrait_config.value();
    r.reject_unknown();
    if (r.failed()) return Error{r.error()};
  }
  {
    TableReader r(section("log"), "log", origin);
    config.log.level = r.get("level", config.log.level);
    r.reject_unknown();
    if (r.failed()) return Error{r.error()};
  }

  config.input.source = resolve(config.input.source, base_dir);
  for (auto& target : config.output.targets) target = resolve(target, base_dir);
  config.output.sdp_path = resolve(config.output.sdp_path, base_dir);
  config.tracker.shape_model_path = resolve(config.tracker.shape_model_path, base_dir);
  config.tracker.pose_model_path = resolve(config.tracker.pose_model_path, base_dir);
  config.tracker.smile_model_path = resolve(config.tracker.smile_model_path, base_dir);
  config.tracker.emotion_model_path = resolve(config.tracker.emotion_model_path, base_dir);
  config.tracker.pdm_model_path = resolve(config.tracker.pdm_model_path, base_dir);
  config.tracker.face3d_model_path = resolve(config.tracker.face3d_model_path, base_dir);
  config.tracker.box_mapping_path = resolve(config.tracker.box_mapping_path, base_dir);
  if (config.avatar.rig.find('/') != std::string::npos || config.avatar.rig.ends_with(".json") ||
      config.avatar.rig.ends_with(".vdfes"))
    config.avatar.rig = resolve(config.avatar.rig, base_dir);
  return validate_config(std::move(config), origin);
}

Result<LoadedConfig> load_config(const std::string& path) {
  Result<std::string> text = read_regular_file(path, kMaxConfigBytes, "config file");
  if (!text.ok()) return text.error();
  std::error_code ec;
  const auto base = fs::absolute(path, ec).parent_path().string();
  return parse_config(text.value(), path, base);
}

}  // namespace toonface::daemon
