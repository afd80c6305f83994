// Builds the pipeline's real parts from a validated Config. Only daemon/
// knows all the stages; this is where they are wired together.
#pragma once

#include "common/result.hpp"
#include "daemon/config.hpp"
#include "daemon/pipeline.hpp"

namespace toonface::daemon {

// `file` applies when input.source is a file (not "v4l2:").
SourceOpener make_source_opener(const InputConfig& input, const io::FileSourceOptions& file);
avatar::MapperSettings mapper_settings(const AvatarConfig& avatar);
tracker::TrackerSettings tracker_settings(const TrackerConfig& tracker);

// Opens the source, loads the tracker's models, creates the renderer and
// opens every sink. Call on the thread that will run the pipeline (the
// renderer's GL context is current on it). The first failure is returned.
// `file_input.realtime` also makes the tracker's acquisition live (never
// waiting for the detector) rather than deterministic.
Result<PipelineParts> assemble_pipeline(const Config& config,
                                        const io::FileSourceOptions& file_input);

}  // namespace toonface::daemon
