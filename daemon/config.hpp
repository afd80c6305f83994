// The one configuration struct, parsed and validated at the edge.
//
// load_config() returns either a Config that every stage may trust, with the
// list of values it had to adjust, or one Error naming the file and the key.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/result.hpp"

namespace toonface::daemon {

struct InputConfig {
  // "v4l2:/dev/videoN" for a camera, anything else is a video file path.
  std::string source = "v4l2:/dev/video0";
  int width_px = 640;
  int height_px = 480;
  double fps = 30;
  // Files only: start again at the end instead of stopping (a looping demo).
  bool loop = false;
  // Files only: deliver at the file's own rate, as a camera would.
  bool realtime = true;
  // Camera: how long read() waits for a frame before the camera counts as lost.
  int timeout_ms = 2000;
  // Camera: how long to wait between attempts to reopen a lost camera.
  int reopen_interval_ms = 1000;

  bool operator==(const InputConfig&) const = default;
};

struct OutputConfig {
  int width_px = 640;
  int height_px = 480;
  int fps = 30;
  // Output URLs (see io::parse_output_url); the default is the virtual
  // camera config/toonface.toml documents.
  std::vector<std::string> targets = {"v4l2:/dev/video10"};
  std::string sdp_path;  // required when a target is rtp://
  int bitrate_kbps = 2000;
  std::string v4l2_format = "yuyv";  // "yuyv" or "i420"
  // A daemon's output that cannot open (a virtual camera not loaded yet, a
  // full disk) is tried again this often while the others run; 0: it is
  // left out until the next reload.
  int reopen_interval_ms = 5000;

  bool operator==(const OutputConfig&) const = default;
};

struct TrackerConfig {
  std::string shape_model_path;  // dlib 68-point model
  std::string pose_model_path;   // models/pose_geometric.json
  // The smallest face the acquisition looks for, frame pixels (any frame
  // size): tracker/face_search.hpp.
  double min_face_px = 40;
  // The old fixed detection scale: read so that a config that still sets it
  // loads (with a warning); it has no effect.
  std::optional<double> deprecated_detect_scale;
  std::string smile_model_path;        // models/smile_svm.json
  std::string emotion_model_path;      // models/emotion_svm.json
  std::string pdm_model_path;          // models/pdm_68.json (shape model)
  std::string face3d_model_path;       // models/face3d_68.json (PnP mean face)
  std::string box_mapping_path;        // models/box_mapping.json (still-image detectors)
  std::string pose_estimator = "pnp";  // "pnp" or "geometric"
  // One Euro filters on the shape model's parameters (tracker/face_tracker.hpp).
  double rigid_min_cutoff_hz = 1.0;
  double rigid_beta = 1.0;
  double shape_min_cutoff_hz = 1.0;
  double shape_beta = 1.0;
  double min_confidence = 0.3;
  int neutral_pose_frames = 0;

  bool operator==(const TrackerConfig&) const = default;
};

// One [avatar.map] entry: y = clamp(sign(x) * scale * (gain * max(0, |x| -
// dead_zone) / scale)^curve, min, max), x = measure - calibrated neutral (see
// avatar::ChannelMap). Angles (yaw, pitch, roll) in degrees, the expression
// channels in 0..1 units (smile 0..100 reads as 0..1).
struct ChannelConfig {
  double gain = 1;
  double dead_zone = 0;  // the file's dead_zone_deg for the angles
  double curve = 1;
  double min = -90;  // min_deg / max_deg for the angles; -1..1 otherwise
  double max = 90;
};

struct AvatarMapConfig {
  ChannelConfig yaw, pitch, roll;
  ChannelConfig smile{.min = -1, .max = 1};
  ChannelConfig eye_open{.min = -1, .max = 1};  // maps the closing, 1 - openness
  ChannelConfig brow{.min = -1, .max = 1};
  ChannelConfig mouth_open{.min = -1, .max = 1};
};

// rig = "portrait" (docs/portrait.md, "In the daemon"): the user's own
// cartoon, built from the first good frontal frames.
inline constexpr const char* kPortraitRig = "portrait";

struct PortraitConfig {
  // Organ class -> variant ("auto": matched on the face). Checked against
  // the organ library when the pipeline is built (the config loader does
  // not read the library).
  std::map<std::string, std::string> organs;
  // Palette key ("hair", "skin", ...) -> "#rrggbb", over the sampled colours.
  std::map<std::string, std::string> colours;
  int frames = 10;         // frontal frames averaged into the shape
  double collect_s = 3.0;  // gathered for this long after the first usable one
  // `run` keeps the portrait in the state directory and starts with it next
  // time (replay always builds its clip's own).
  bool keep = true;
  std::string library_path;  // models/portrait/organs.json
  std::string stats_path;    // models/portrait/face_stats.json
  bool operator==(const PortraitConfig&) const = default;
};

struct AvatarConfig {
  std::array<int, 4> background_rgba = {48, 160, 96, 255};
  double lost_ease_s = 0.6;   // tracking lost -> neutral over this time
  double found_ease_s = 0.3;  // face found -> back to the tracked pose
  double follow_s = 0.05;     // time constant the avatar follows the face with
  // A rig name ("kid", "cat": models/rigs/NAME.json), a rig file path, or
  // "portrait"; after loading, the path (or "portrait").
  std::string rig = "kid";
  PortraitConfig portrait;
  bool is_portrait() const { return rig == kPortraitRig; }
  double calibrate_s = 2.0;      // seconds of tracking averaged into the neutral face
  bool auto_blink = true;        // blink by itself when the eyes are not tracked
  double breath_period_s = 4.5;  // 0: no breathing
  // One Euro smoothing of the expression channels (0: off).
  double expression_min_cutoff_hz = 1.0;
  double expression_beta = 3.0;
  AvatarMapConfig map;
};

struct LogConfig {
  std::string level = "info";  // trace, debug, info, warn, error
};

struct Config {
  InputConfig input;
  OutputConfig output;
  TrackerConfig tracker;
  AvatarConfig avatar;
  LogConfig log;
};

struct LoadedConfig {
  Config config;
  std::vector<std::string> adjustments;  // "output.width: 641 -> 640 (must be even)"
};

// Defaults for everything, with model paths found by default_models_dir().
Config default_config();

// Parses TOML text. `origin` names the file in messages; relative paths in
// the file are resolved against `base_dir`.
Result<LoadedConfig> parse_config(const std::string& toml_text, const std::string& origin,
                                  const std::string& base_dir);
Result<LoadedConfig> load_config(const std::string& path);

// Checks and adjusts a Config built in code (the replay command). Errors
// name the key as the TOML file would.
Result<LoadedConfig> validate_config(Config config, const std::string& origin);

// The folder of the shipped models when the config does not name a file:
// $TOONFACE_MODELS; else share/toonface/models of the prefix the executable
// is installed in (../share/toonface/models from its bin/), when that folder
// exists; else, for an executable of a build tree (toonface, the tests, the
// benches), its checkout's models/; else that installed folder anyway, so
// that the missing file's error names it. An installed binary never reads a
// checkout, even one still on disk.
std::string default_models_dir();

// The file a rig setting names: a path (with a '/' or ending in .json or
// .vdfes) as it is; a bare name one of the shipped rigs in
// default_models_dir()/rigs/: NAME.json (a 2.5D rig), else NAME.vdfes when
// that exists (a premium rig, docs/vdfes.md).
std::string rig_file(const std::string& setting);

// The checkout this executable was built from, when it runs from that
// checkout's build folder; nullopt for an installed copy.
std::optional<std::string> build_tree_source_dir();

// The shared test data of `eval` and `eval-expression` when --data is not
// given: $TOONFACE_DATA; else, from a build tree, ../shared/data beside the
// checkout; else "" (no default: the caller asks for --data).
std::string default_data_dir();

}  // namespace toonface::daemon
