#include "daemon/assemble.hpp"

#include <spdlog/spdlog.h>

namespace toonface::daemon {

SourceOpener make_source_opener(const InputConfig& input, const io::FileSourceOptions& file) {
  return [input, file]() -> Result<std::unique_ptr<io::FrameSource>> {
    constexpr std::string_view kV4l2 = "v4l2:";
    if (input.source.starts_with(kV4l2)) {
      io::V4l2SourceOptions options;
      options.width_px = input.width_px;
      options.height_px = input.height_px;
      options.fps = input.fps;
      options.timeout_ms = input.timeout_ms;
      return io::open_v4l2_source(input.source.substr(kV4l2.size()), options);
    }
    return io::open_file_source(input.source, file);
  };
}

avatar::MapperSettings mapper_settings(const AvatarConfig& avatar) {
  avatar::MapperSettings settings;
  settings.lost_ease_s = avatar.lost_ease_s;
  settings.found_ease_s = avatar.found_ease_s;
  settings.follow_s = avatar.follow_s;
  settings.calibrate_s = avatar.calibrate_s;
  settings.auto_blink = avatar.auto_blink;
  settings.breath_period_s = avatar.breath_period_s;
  settings.expression_filter.min_cutoff_hz = avatar.expression_min_cutoff_hz;
  settings.expression_filter.beta = avatar.expression_beta;
  auto channel = [](const ChannelConfig& c) {
    return avatar::ChannelMap{
        .gain = c.gain, .dead_zone = c.dead_zone, .curve = c.curve, .min = c.min, .max = c.max};
  };
  settings.yaw = channel(avatar.map.yaw);
  settings.pitch = channel(avatar.map.pitch);
  settings.roll = channel(avatar.map.roll);
  settings.smile = channel(avatar.map.smile);
  settings.eye_open = channel(avatar.map.eye_open);
  settings.brow = channel(avatar.map.brow);
  settings.mouth_open = channel(avatar.map.mouth_open);
  return settings;
}

tracker::TrackerSettings tracker_settings(const TrackerConfig& tracker) {
  tracker::TrackerSettings settings;
  settings.shape_model_path = tracker.shape_model_path;
  settings.pose_model_path = tracker.pose_model_path;
  settings.min_face_px = tracker.min_face_px;
  settings.smile_model_path = tracker.smile_model_path;
  settings.emotion_model_path = tracker.emotion_model_path;
  settings.pdm_path = tracker.pdm_model_path;
  settings.face3d_path = tracker.face3d_model_path;
  settings.box_mapping_path = tracker.box_mapping_path;
  settings.pose_estimator = tracker.pose_estimator == "geometric"
                                ? tracker::PoseEstimator::kGeometric
                                : tracker::PoseEstimator::kPnp;
  settings.rigid_filter.min_cutoff_hz = tracker.rigid_min_cutoff_hz;
  settings.rigid_filter.beta = tracker.rigid_beta;
  settings.shape_filter.min_cutoff_hz = tracker.shape_min_cutoff_hz;
  settings.shape_filter.beta = tracker.shape_beta;
  settings.min_confidence = tracker.min_confidence;
  settings.neutral_pose_frames = tracker.neutral_pose_frames;
  return settings;
}

Result<PipelineParts> assemble_pipeline(const Config& config,
                                        const io::FileSourceOptions& file_input) {
  const bool realtime_input = file_input.realtime;
  PipelineParts parts;
  parts.reopen = make_source_opener(config.input, file_input);
  auto source = parts.reopen();
  if (!source.ok()) return source.error();
  parts.source = std::move(source.value());
  spdlog::info("input: {}", parts.source->info().description);

  tracker::TrackerSettings settings = tracker_settings(config.tracker);
  // A live source must never wait for the detector; a replay as fast as
  // possible must not depend on the machine's speed.
  settings.deterministic_acquisition = !realtime_input;
  auto face_tracker = tracker::FaceTracker::create(settings);
  if (!face_tracker.ok()) return face_tracker.error();
  parts.tracker = std::move(face_tracker.value());
  spdlog::debug(
      "tracker: {} pose, faces from {} px, min confidence {}, rigid filter {} Hz / beta {}, shape "
      "filter {} Hz / beta {}, {} acquisition",
      config.tracker.pose_estimator, config.tracker.min_face_px, config.tracker.min_confidence,
      config.tracker.rigid_min_cutoff_hz, config.tracker.rigid_beta,
      config.tracker.shape_min_cutoff_hz, config.tracker.shape_beta,
      settings.deterministic_acquisition ? "deterministic" : "live");

  avatar::RenderSettings render;
  render.width_px = config.output.width_px;
  render.height_px = config.output.height_px;
  render.background_rgba = config.avatar.background_rgba;
  render.rig_path = config.avatar.rig;
  auto renderer = avatar::Renderer::create(render);
  if (!renderer.ok()) return renderer.error();
  parts.renderer = std::move(renderer.value());
  spdlog::info("renderer: {} at {}x{}", parts.renderer->gl_renderer(), render.width_px,
               render.height_px);

  io::SinkOptions sink_options;
  sink_options.width_px = config.output.width_px;
  sink_options.height_px = config.output.height_px;
  sink_options.fps = config.output.fps;
  sink_options.sdp_path = config.output.sdp_path;
  sink_options.bitrate_kbps = config.output.bitrate_kbps;
  sink_options.v4l2_format = config.output.v4l2_format == "i420" ? io::V4l2OutputFormat::kI420
                                                                 : io::V4l2OutputFormat::kYuyv;
  for (const auto& target : config.output.targets) {
    auto spec = io::parse_output_url(target);
    if (!spec.ok()) return spec.error();
    auto sink = io::open_sink(spec.value(), sink_options);
    if (!sink.ok()) return sink.error();
    spdlog::info("output: {}", sink.value()->describe());
    spdlog::debug("output {}: {}x{} at {} fps, {} kbit/s (files, RTP), {} (v4l2), {}", target,
                  sink_options.width_px, sink_options.height_px, sink_options.fps,
                  sink_options.bitrate_kbps, config.output.v4l2_format,
                  sink.value()->wants_fixed_rate() ? "written at a fixed rate by the output thread"
                                                   : "written by the render loop");
    parts.sinks.push_back(std::move(sink.value()));
  }
  return parts;
}

}  // namespace toonface::daemon
