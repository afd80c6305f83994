// The subcommands of `toonface`. Each returns the process exit code:
// 0 success, 1 a runtime failure (bad input, device, model), 2 a usage or
// config error. Each prints its failure as one line on stderr.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace toonface::daemon {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

struct RunArgs {
  std::string config_path;
  bool preview = false;  // a window showing the avatar, when there is a display
  // Optional: the tracking JSON (README, "Tracking JSON") of every analysed
  // camera frame, one line each, for finding out what the tracker saw.
  std::string track_log_path;
};
int run_daemon(const RunArgs& args);

struct ReplayArgs {
  std::string input;
  std::vector<std::string> outputs;
  std::string sdp_path;
  bool realtime = false;
  // 0: the config's output.fps / output.width and height (30, 640x480 by
  // default); else these override it.
  int fps = 0;
  int width_px = 0;
  int height_px = 0;
  // Optional: a config file for everything but [input] and the output's
  // targets and SDP (the clip, --output and --sdp take their place).
  std::string config_path;
  bool preview = false;  // a window showing the avatar, when there is a display
  // Optional: one JSON line per rendered frame, the rig parameters drawn
  // (`{"tick":N,"t_ms":...,"tracked":bool,"params":{...}}`).
  std::string params_log_path;
};
int run_replay(const ReplayArgs& args);

// An image that cannot be read gets one error line and is skipped; the
// others are still tracked, and the exit code is then 1.
struct TrackImageArgs {
  std::vector<std::string> images;
  bool assume_face = false;
  std::string config_path;  // optional: its [tracker] (and [log]) settings
};
int run_track_image(const TrackImageArgs& args);

struct TrackVideoArgs {
  std::string input;
  std::string config_path;  // optional: its [tracker] (and [log]) settings
};
int run_track_video(const TrackVideoArgs& args);

struct RenderArgs {
  std::vector<std::string> params;  // NAME=VALUE
  std::string out_path;
  std::string sheet_path;   // a contact sheet instead of one frame (cells of the size)
  std::string rig = "kid";  // a rig name (models/rigs/NAME.json) or a rig file path
  int width_px = 640;
  int height_px = 480;
};
int run_render(const RenderArgs& args);

struct BenchArgs {
  std::string input;
  int cores = 0;         // 0: measure on one core and on two, each in a child process
  std::string sink_dir;  // where the encode stage writes (a temp dir when empty)
};
int run_bench(const BenchArgs& args);

struct TrainPoseArgs {
  std::string data_dir;   // smile/genki4k
  std::string video_dir;  // video/ (webcam, ytf and their CLM references); empty: GENKI only
  std::string out_path;
};
int run_train_pose(const TrainPoseArgs& args);

struct SizePx {
  int width_px = 0;
  int height_px = 0;
};
// "640x480" -> {640, 480}; nullopt when malformed.
std::optional<SizePx> parse_size(const std::string& text);

}  // namespace toonface::daemon
