// Builds the pipeline's real parts from a validated Config. Only daemon/
// knows all the stages; this is where they are wired together.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "avatar/rig.hpp"
#include "common/result.hpp"
#include "daemon/config.hpp"
#include "daemon/pipeline.hpp"

namespace toonface::daemon {

// `file` applies when input.source is a file (not "v4l2:").
SourceOpener make_source_opener(const InputConfig& input, const io::FileSourceOptions& file);
avatar::MapperSettings mapper_settings(const AvatarConfig& avatar);
tracker::TrackerSettings tracker_settings(const TrackerConfig& tracker);

// The parts one by one (any thread, but the renderer's).
// The tracker loads its models (0.1-1 s).
Result<std::unique_ptr<tracker::FaceTracker>> create_tracker(const Config& config,
                                                             bool realtime_input);
avatar::RenderSettings render_settings(const Config& config);
// The rig a pipeline starts with: the one config.avatar.rig names; with
// rig = "portrait", the portrait kept in `kept_portrait` when that names a
// file that loads as a rig (kept = true), else the generic rig shown until
// a portrait is built (the kid). A kept file that does not load is said
// once and passed over. Any thread.
struct StartRig {
  avatar::Rig rig;
  bool kept_portrait = false;
};
Result<StartRig> start_rig(const Config& config, const std::string& kept_portrait);
// On the thread that renders (its GL context is current there). With `rig`
// already loaded, or else the one config.avatar.rig names.
Result<std::unique_ptr<avatar::Renderer>> create_renderer(const Config& config,
                                                          std::optional<avatar::Rig> rig);
io::SinkOptions sink_options(const OutputConfig& output);
// Opens one parsed target; a file target writes `file_path` instead when
// that is not empty (a daemon's numbered recording).
Result<std::unique_ptr<io::FrameSink>> open_output(io::OutputSpec spec, const OutputConfig& output,
                                                   const std::string& file_path);
// Closes a sink that must leave nothing behind (an output opened for a run
// that does not happen) and removes `file_path` unless it is empty.
void close_and_remove(std::unique_ptr<io::FrameSink>& sink, const std::string& file_path);

// Opens the source, loads the tracker's models, creates the renderer and
// opens every sink. Call on the thread that will run the pipeline (the
// renderer's GL context is current on it). The first failure is returned,
// and the files opened before it are removed.
// `file_input.realtime` also makes the tracker's acquisition live (never
// waiting for the detector) rather than deterministic.
Result<PipelineParts> assemble_pipeline(const Config& config,
                                        const io::FileSourceOptions& file_input);

}  // namespace toonface::daemon
