#include "daemon/assemble.hpp"

#include <spdlog/spdlog.h>

#include <filesystem>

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

Result<std::unique_ptr<tracker::FaceTracker>> create_tracker(const Config& config,
                                                             bool realtime_input) {
  tracker::TrackerSettings settings = tracker_settings(config.tracker);
  // A live source must never wait for the detector; a replay as fast as
  // possible must not depend on the machine's speed.
  settings.deterministic_acquisition = !realtime_input;
  auto face_tracker = tracker::FaceTracker::create(settings);
  if (!face_tracker.ok()) return face_tracker.error();
  spdlog::debug(
      "tracker: {} pose, faces from {} px, min confidence {}, rigid filter {} Hz / beta {}, shape "
      "filter {} Hz / beta {}, {} acquisition",
      config.tracker.pose_estimator, config.tracker.min_face_px, config.tracker.min_confidence,
      config.tracker.rigid_min_cutoff_hz, config.tracker.rigid_beta,
      config.tracker.shape_min_cutoff_hz, config.tracker.shape_beta,
      settings.deterministic_acquisition ? "deterministic" : "live");
  return std::move(face_tracker.value());
}

Result<StartRig> start_rig(const Config& config, const std::string& kept_portrait) {
  if (!config.avatar.is_portrait()) {
    auto rig = avatar::load_rig(config.avatar.rig);
    if (!rig.ok()) return rig.error();
    return StartRig{std::move(rig).value(), false};
  }
  std::error_code ec;
  if (!kept_portrait.empty() && std::filesystem::exists(kept_portrait, ec)) {
    auto kept = avatar::load_rig(kept_portrait);
    if (kept.ok()) {
      spdlog::info("portrait: the one kept in {} (SIGUSR2 makes a new one)", kept_portrait);
      return StartRig{std::move(kept).value(), true};
    }
    spdlog::warn("portrait: the kept one is passed over ({}); a new one is made",
                 kept.error().message);
  }
  auto generic = avatar::load_rig(avatar::builtin_rig_path("kid"));
  if (!generic.ok()) return generic.error();
  spdlog::info(
      "portrait: the kid is shown until the portrait is made from the first frontal frames");
  return StartRig{std::move(generic).value(), false};
}

avatar::RenderSettings render_settings(const Config& config) {
  avatar::RenderSettings render;
  render.width_px = config.output.width_px;
  render.height_px = config.output.height_px;
  render.background_rgba = config.avatar.background_rgba;
  render.rig_path = config.avatar.rig;
  return render;
}

Result<std::unique_ptr<avatar::Renderer>> create_renderer(const Config& config,
                                                          std::optional<avatar::Rig> rig) {
  const avatar::RenderSettings settings = render_settings(config);
  auto renderer = rig ? avatar::Renderer::create(settings, std::move(*rig))
                      : avatar::Renderer::create(settings);
  if (!renderer.ok()) return renderer.error();
  spdlog::info("renderer: {} at {}x{}", renderer.value()->gl_renderer(), settings.width_px,
               settings.height_px);
  return std::move(renderer.value());
}

io::SinkOptions sink_options(const OutputConfig& output) {
  io::SinkOptions options;
  options.width_px = output.width_px;
  options.height_px = output.height_px;
  options.fps = output.fps;
  options.sdp_path = output.sdp_path;
  options.bitrate_kbps = output.bitrate_kbps;
  options.v4l2_format =
      output.v4l2_format == "i420" ? io::V4l2OutputFormat::kI420 : io::V4l2OutputFormat::kYuyv;
  return options;
}

Result<std::unique_ptr<io::FrameSink>> open_output(io::OutputSpec spec, const OutputConfig& output,
                                                   const std::string& file_path) {
  if (spec.kind == io::SinkKind::kFile && !file_path.empty()) spec.target = file_path;
  const io::SinkOptions options = sink_options(output);
  auto sink = io::open_sink(spec, options);
  if (!sink.ok()) return sink.error();
  spdlog::info("output: {}", sink.value()->describe());
  spdlog::debug("output {}: {}x{} at {} fps, {} kbit/s (files, RTP), {} (v4l2), {}", spec.target,
                options.width_px, options.height_px, options.fps, options.bitrate_kbps,
                output.v4l2_format,
                sink.value()->wants_fixed_rate() ? "written at a fixed rate by the output thread"
                                                 : "written by the render loop");
  return std::move(sink.value());
}

void close_and_remove(std::unique_ptr<io::FrameSink>& sink, const std::string& file_path) {
  if (!sink) return;
  (void)sink->close();
  sink.reset();
  std::error_code ignored;
  if (!file_path.empty()) std::filesystem::remove(file_path, ignored);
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

  auto face_tracker = create_tracker(config, realtime_input);
  if (!face_tracker.ok()) return face_tracker.error();
  parts.tracker = std::move(face_tracker.value());

  // (A replay builds its clip's own portrait: it never reads a kept one.)
  auto rig = start_rig(config, "");
  if (!rig.ok()) return rig.error();
  auto renderer = create_renderer(config, std::move(rig->rig));
  if (!renderer.ok()) return renderer.error();
  parts.renderer = std::move(renderer.value());

  for (const auto& target : config.output.targets) {
    auto spec = io::parse_output_url(target);
    auto sink = spec.ok() ? open_output(spec.value(), config.output, "")
                          : Result<std::unique_ptr<io::FrameSink>>(spec.error());
    if (!sink.ok()) {
      // No stubs: the files opened before this one go (their headers only).
      for (std::size_t i = 0; i < parts.sinks.size(); ++i) {
        const auto earlier = io::parse_output_url(config.output.targets[i]);
        close_and_remove(parts.sinks[i], earlier.ok() && earlier.value().kind == io::SinkKind::kFile
                                             ? earlier.value().target
                                             : "");
      }
      return sink.error();
    }
    parts.sinks.push_back(std::move(sink.value()));
  }
  return parts;
}

}  // namespace toonface::daemon
