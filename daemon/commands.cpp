#include "daemon/commands.hpp"

#include <malloc.h>
#include <spdlog/spdlog.h>
#include <systemd/sd-daemon.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "avatar/params.hpp"
#include "avatar/sheet.hpp"
#include "daemon/assemble.hpp"
#include "daemon/command_support.hpp"
#include "daemon/daemon_parts.hpp"
#include "daemon/face_json.hpp"
#include "daemon/json_lines_log.hpp"
#include "daemon/logging.hpp"
#include "daemon/portrait_builder.hpp"
#include "daemon/pose_sources.hpp"
#include "daemon/preview.hpp"
#include "daemon/reloader.hpp"
#include "daemon/signals.hpp"
#include "tracker/pose_training.hpp"

namespace toonface::daemon {
namespace {

namespace fs = std::filesystem;

// With rig = "portrait": this pipeline run's portrait builder, whose
// portraits go to the render loop through control.pending_rig; null for
// another rig. `keep_file` (empty: none) is where it keeps them.
Result<std::unique_ptr<PortraitBuilder>> portrait_builder_for(const Config& config,
                                                              const std::string& origin,
                                                              const std::string& keep_file,
                                                              PipelineControl& control) {
  if (!config.avatar.is_portrait()) return std::unique_ptr<PortraitBuilder>{};
  return PortraitBuilder::create(config.avatar.portrait, origin, keep_file,
                                 [&control](avatar::Rig rig) {
                                   std::lock_guard lock(control.mutex);
                                   control.pending_rig = std::move(rig);
                                 });
}

std::function<void(const cv::Mat&, const tracker::FaceState&)> portrait_tap(
    PortraitBuilder* builder) {
  if (builder == nullptr) return {};
  return [builder](const cv::Mat& bgr, const tracker::FaceState& state) {
    builder->offer(bgr, state);
  };
}

void log_report(const PipelineReport& r) {
  const double tracked_pct =
      r.frames_analysed > 0 ? 100.0 * static_cast<double>(r.frames_tracked) / r.frames_analysed : 0;
  spdlog::info(
      "frames: captured {}, dropped {} (slot) + {} (no buffer), analysed {}, tracked {:.1f}%, "
      "rendered {}, late ticks {}, repeated {} (camera output, renderer late), output errors {}, "
      "input losses {}; {:.2f} s",
      r.frames_captured, r.frames_dropped_slot, r.frames_dropped_no_buffer, r.frames_analysed,
      tracked_pct, r.frames_rendered, r.late_ticks, r.frames_repeated, r.sink_errors,
      r.source_losses, r.wall_s);
  if (r.sink_dropped > 0 || r.output_superseded > 0)
    spdlog::info(
        "output: {} frames not passed on by a sink (a camera nobody reads), {} rendered frames "
        "replaced before an output tick",
        r.sink_dropped, r.output_superseded);
  if (r.frames_track_failed > 0)
    spdlog::warn("the tracker failed on {} frames; they count as not tracked",
                 r.frames_track_failed);
}

// The --preview window, or none when it cannot open here: the run goes on
// without it (a daemon must not die for a window), after one line saying why.
std::unique_ptr<Preview> open_preview(bool wanted, const OutputConfig& output) {
  if (!wanted) return nullptr;
  auto preview =
      Preview::open(PreviewOptions{.width_px = output.width_px, .height_px = output.height_px});
  if (!preview.ok()) {
    print_warning("--preview: " + preview.error().message + "; running without the window");
    return nullptr;
  }
  return std::move(preview.value());
}

// Feeds the preview from the render loop (it copies and returns at once).
std::function<void(const ImageView&)> preview_tap(Preview* preview) {
  if (preview == nullptr) return {};
  return [preview](const ImageView& image) { preview->show(image); };
}

void log_preview(const Preview* preview) {
  if (preview != nullptr) spdlog::info("preview: {} frames drawn", preview->frames_drawn());
}

// The replay's --output/--sdp mistakes, named by flag: a usage error, found
// before anything is opened.
std::optional<std::string> check_output_flags(const std::vector<std::string>& outputs,
                                              const std::string& sdp_path) {
  std::string rtp_target;
  for (const auto& target : outputs) {
    auto spec = io::parse_output_url(target);
    if (!spec.ok()) return "--output " + spec.error().message;
    if (spec.value().kind == io::SinkKind::kRtp && rtp_target.empty()) rtp_target = target;
  }
  if (!rtp_target.empty() && sdp_path.empty())
    return "--sdp FILE: required with the rtp:// output " + rtp_target +
           " (receivers open the stream from it)";
  if (rtp_target.empty() && !sdp_path.empty())
    return "--sdp " + sdp_path + ": describes an RTP stream, but no --output is rtp://HOST:PORT";
  return std::nullopt;
}

// This process's resident anonymous and file-backed kB (/proc/self/status
// RssAnon, RssFile; 0 where the kernel does not say): the soak compares
// them after each restart, at the same point of every run, so a restart's
// passing allocations do not look like growth.
std::pair<long, long> resident_kb() {
  std::ifstream in("/proc/self/status");
  long anon = 0, file = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.starts_with("RssAnon:")) anon = std::atol(line.c_str() + 8);
    if (line.starts_with("RssFile:")) file = std::atol(line.c_str() + 8);
  }
  return {anon, file};
}

}  // namespace

std::unique_ptr<tracker::FaceTracker> create_tracker_or_report(const Config& config) {
  auto created = tracker::FaceTracker::create(tracker_settings(config.tracker));
  if (!created.ok()) {
    print_error(created.error().message);
    return nullptr;
  }
  return std::move(created.value());
}

Result<cv::Mat> read_image(const std::string& path, int imread_flags) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return Error{path + ": is a folder, not an image"};
  std::ifstream file(path, std::ios::binary);
  if (!file) return Error{path + ": cannot open the image: " + std::strerror(errno)};
  const std::vector<char> bytes{std::istreambuf_iterator<char>(file),
                                std::istreambuf_iterator<char>()};
  if (file.bad()) return Error{path + ": cannot read the image: " + std::strerror(errno)};
  cv::Mat image;
  try {
    image = cv::imdecode(bytes, imread_flags);
  } catch (const cv::Exception& e) {
    return Error{path + ": cannot decode the image (" + e.msg + ")"};
  }
  if (image.empty()) return Error{path + ": not an image (no decoder recognises its contents)"};
  return image;
}

void label_sheet(cv::Mat& sheet, const std::vector<avatar::SheetCell>& cells, int cell_width_px,
                 int cell_height_px) {
  const double scale = std::max(0.3, cell_height_px / 420.0);
  const int thin = std::max(1, static_cast<int>(std::lround(2 * scale)));
  const cv::Scalar light =
      sheet.channels() == 4 ? cv::Scalar(255, 255, 255, 255) : cv::Scalar(255, 255, 255);
  const cv::Scalar dark =
      sheet.channels() == 4 ? cv::Scalar(30, 30, 30, 255) : cv::Scalar(30, 30, 30);
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const int x0 = static_cast<int>(k % avatar::kSheetColumns) * cell_width_px;
    const int y0 = static_cast<int>(k / avatar::kSheetColumns) * cell_height_px;
    if (y0 + cell_height_px > sheet.rows || x0 + cell_width_px > sheet.cols) break;
    const cv::Point at(x0 + 4 * thin, y0 + cell_height_px - 4 * thin);
    cv::putText(sheet, cells[k].label, at, cv::FONT_HERSHEY_SIMPLEX, scale, dark, 3 * thin,
                cv::LINE_AA);
    cv::putText(sheet, cells[k].label, at, cv::FONT_HERSHEY_SIMPLEX, scale, light, thin,
                cv::LINE_AA);
  }
}

Result<cv::Mat> read_gray_image(const std::string& path) {
  return read_image(path, cv::IMREAD_GRAYSCALE);
}

std::optional<Config> config_or_report(const std::string& path) {
  if (path.empty()) return default_config();
  auto loaded = load_config(path);
  if (!loaded.ok()) {
    print_error(loaded.error().message);
    return std::nullopt;
  }
  set_log_level(loaded.value().config.log.level);
  for (const auto& note : loaded.value().adjustments) spdlog::warn("adjusted {}", note);
  return loaded.value().config;
}

std::optional<SizePx> parse_size(const std::string& text) {
  const auto x = text.find('x');
  if (x == std::string::npos) return std::nullopt;
  SizePx size;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  auto w = std::from_chars(begin, begin + x, size.width_px);
  auto h = std::from_chars(begin + x + 1, end, size.height_px);
  if (w.ec != std::errc() || w.ptr != begin + x || h.ec != std::errc() || h.ptr != end)
    return std::nullopt;
  return size;
}

int run_replay(const ReplayArgs& args) {
  if (auto misuse = check_output_flags(args.outputs, args.sdp_path)) {
    print_error(*misuse);
    return kExitUsage;
  }
  Config config = default_config();
  if (!args.config_path.empty()) {
    auto loaded = load_config(args.config_path);
    if (!loaded.ok()) {
      print_error(loaded.error().message);
      return kExitUsage;
    }
    config = loaded.value().config;
  }
  config.input.source = args.input;
  config.input.realtime = args.realtime;
  config.input.loop = false;
  config.output.targets = args.outputs;
  config.output.sdp_path = args.sdp_path;
  if (args.fps > 0) config.output.fps = args.fps;
  if (args.width_px > 0) {
    config.output.width_px = args.width_px;
    config.output.height_px = args.height_px;
  }
  auto validated = validate_config(config, "replay");
  if (!validated.ok()) {
    print_error(validated.error().message);
    return kExitUsage;
  }
  config = validated.value().config;
  set_log_level(config.log.level);
  for (std::string note : validated.value().adjustments) {
    // An odd --size is the flag's, not the config's.
    if (args.width_px > 0 && note.starts_with("output."))
      note = "--size " + std::to_string(args.width_px) + "x" + std::to_string(args.height_px) +
             ": " + note.substr(std::string("output.").size());
    spdlog::warn("adjusted {}", note);
  }

  // From here the replay stops by itself on a signal: the pipeline checks
  // control.stop before its first frame, and the video is finalized. (While
  // the config was read, a hang there was the signal thread's to end.)
  PipelineControl control;
  const OnStop stop_pipeline([&] { control.stop = true; });
  // A cut file, or one without frames, is the source's error at its end
  // (io::FileSourceOptions::require_complete), as in track-video.
  const std::string origin = args.config_path.empty() ? "replay" : args.config_path;
  auto portrait = portrait_builder_for(config, origin, "", control);
  if (!portrait.ok()) {
    print_error(portrait.error().message);
    return kExitUsage;
  }
  auto parts = assemble_pipeline(
      config, io::FileSourceOptions{.realtime = args.realtime, .require_complete = true});
  if (!parts.ok()) {
    print_error(parts.error().message);
    return kExitFailure;
  }
  PipelineOptions options;
  options.analysed_tap = portrait_tap(portrait->get());
  options.pacing = args.realtime ? Pacing::kRealtime : Pacing::kAsFastAsPossible;
  options.output_fps = config.output.fps;
  options.keep_alive = false;
  options.mapper = mapper_settings(config.avatar);
  const std::unique_ptr<Preview> preview = open_preview(args.preview, config.output);
  options.frame_tap = preview_tap(preview.get());
  std::optional<JsonLinesLog> params_log;
  TickObserver log_params;
  if (!args.params_log_path.empty()) {
    auto opened = JsonLinesLog::open(args.params_log_path, "the parameter log",
                                     JsonLinesLog::Flush::kAtClose);
    if (!opened.ok()) {
      print_error(opened.error().message);
      return kExitFailure;
    }
    params_log = std::move(opened).value();
    const double tick_ms = 1000.0 / options.output_fps;
    // A failed write is reported by close(), below.
    log_params = [&](std::uint64_t tick, const avatar::RigParams& params,
                     const tracker::FaceState& face) {
      params_log->write({
          {"tick", tick},
          {"t_ms", std::round(static_cast<double>(tick) * tick_ms * 100.0) / 100.0},
          {"tracked", face.tracked},
          {"params", rig_params_json(params)},
      });
    };
  }
  const PipelineReport report =
      run_pipeline(std::move(parts.value()), options, control, log_params);
  log_report(report);
  log_preview(preview.get());
  if (params_log) {
    if (const Status closed = params_log->close(); !closed.ok()) {
      print_error(closed.error().message);
      return kExitFailure;
    }
  }
  if (report.source_error) {
    print_error(report.source_error->message);
    return kExitFailure;
  }
  // Stopped by a signal, the output is finalized but short, by request
  // (main() exits 128 + the signal; the source never reached its end, where
  // it checks it was complete).
  return report.sink_errors == 0 ? kExitOk : kExitFailure;
}

int run_daemon(const RunArgs& args) {
  // Large buffers (frames, the renderer's, the encoders') come and go with
  // each pipeline run. glibc raises its mmap threshold to the size of the
  // first mapped block freed, after which such buffers come from the heap
  // and fragment it; a fixed threshold keeps them mapped, so a restart
  // gives them back whole.
  mallopt(M_MMAP_THRESHOLD, 256 * 1024);
  // First, so that a stop while the config is read or the models load ends
  // the daemon too: the pipeline checks control.stop before its first tick.
  PipelineControl control;
  std::atomic<bool> quit{false};
  // rig = "portrait": the running pipeline's builder (SIGUSR2 reaches it).
  std::mutex portrait_mutex;
  std::unique_ptr<PortraitBuilder> portrait;
  Reloader reloader(args.config_path, control);
  SignalWatcher signals(
      [&] {
        quit = true;
        control.stop = true;
      },
      [&] { reloader.request(); },
      [&] {
        control.recalibrations.fetch_add(1);
        spdlog::info(
            "recalibrating: the user's rest (eyes, brows, mouth, head pose) is "
            "estimated again from the next frames");
      },
      [&] {
        std::lock_guard lock(portrait_mutex);
        if (portrait)
          portrait->rebuild();
        else
          spdlog::info("SIGUSR2 (make the portrait again): the rig is not \"portrait\"");
      });

  auto loaded = load_config(args.config_path);
  if (!loaded.ok()) {
    print_error(loaded.error().message);
    return kExitUsage;
  }
  set_log_level(loaded.value().config.log.level);
  for (const auto& note : loaded.value().adjustments) spdlog::warn("adjusted {}", note);

  // One window for the daemon's life, across pipeline restarts on reload.
  const std::unique_ptr<Preview> preview = open_preview(args.preview, loaded.value().config.output);
  std::optional<JsonLinesLog> track_log;
  if (!args.track_log_path.empty()) {
    auto opened =
        JsonLinesLog::open(args.track_log_path, "the track log", JsonLinesLog::Flush::kEveryLine);
    if (!opened.ok()) {
      print_error(opened.error().message);
      return kExitFailure;
    }
    track_log = std::move(opened).value();
  }
  // On the track thread: a failed write is reported once, and the daemon
  // goes on without the log.
  auto log_state = [&](const tracker::FaceState& state) {
    if (const auto failed = track_log->write(frame_json(state)))
      spdlog::error("{}; not writing it any more", failed->message);
  };

  if (auto checked = portrait_builder_for(loaded.value().config, args.config_path, "", control);
      !checked.ok()) {
    print_error(checked.error().message);
    return kExitUsage;
  }
  auto started = start_parts(loaded.value().config);
  if (!started.ok()) {
    print_error(started.error().message);
    return kExitFailure;
  }
  RunningParts running = std::move(started.value());
  reloader.start(running);
  // Outputs kept across a restart go on with the clock of the first run
  // (their pts keep rising); new ones start at their own first frame.
  using Clock = std::chrono::steady_clock;
  const Clock::time_point first_start = Clock::now();
  PortraitConfig portrait_config;
  for (bool first = true;; first = false) {
    const Config config = reloader.current_config();
    PipelineOptions options;
    options.pacing = Pacing::kRealtime;
    options.output_fps = config.output.fps;
    options.keep_alive = true;
    options.restart_at_end = config.input.loop;
    options.reopen_interval_ms = config.input.reopen_interval_ms;
    options.mapper = mapper_settings(config.avatar);
    options.frame_tap = preview_tap(preview.get());
    if (track_log) options.state_tap = log_state;
    {
      // A new run, a new builder (the old one's worker is joined here).
      // One that starts with the kept portrait is done until SIGUSR2, or
      // until [avatar.portrait] changes.
      std::lock_guard lock(portrait_mutex);
      const bool portrait_changed = !first && !(portrait_config == config.avatar.portrait);
      portrait_config = config.avatar.portrait;
      portrait.reset();
      const std::string keep = kept_portrait_file(config);
      auto made = portrait_builder_for(config, args.config_path, keep, control);
      if (!made.ok()) {
        spdlog::error("portrait: {}; the rig shown stays", made.error().message);
      } else if ((portrait = std::move(made).value())) {
        if (portrait_changed)
          portrait->rebuild();
        else if (!keep.empty() && avatar::load_rig(keep).ok())
          portrait->mark_done();
      }
      options.analysed_tap = portrait_tap(portrait.get());
    }
    if (!first) {
      const double period_s = 1.0 / config.output.fps;
      const auto ticks = static_cast<std::int64_t>(
          std::chrono::duration<double>(Clock::now() - first_start).count() / period_s);
      options.pts_origin_us = std::llround(static_cast<double>(ticks + 1) * period_s * 1e6);
    }
    sd_notify(0, "READY=1");
    spdlog::info("running");
    const PipelineReport report = run_pipeline_keeping_parts(running.parts, options, control);
    log_report(report);
    if (quit.load()) break;
    std::optional<NextParts> next = reloader.take();
    if (!next) {  // the source ended for good (a file without input.loop)
      spdlog::info("the input ended");
      break;
    }
    const Status committed = commit_restart(running, std::move(*next));
    if (!committed.ok())
      spdlog::error("reload refused, keeping the current pipeline: {}", committed.error().message);
    reloader.finish(committed.ok() ? &running : nullptr);
    // What the old run freed (its threads' buffers, the old renderer, the
    // reload thread's parsed rig) stays in glibc's per-thread arenas, which
    // do not shrink by themselves: without this the soak's RSS rose in steps
    // of 10-15 MB over restarts (bench/soak.sh, 14 min, a restart every
    // 40 s: +2044 kB/min; without restarts it stays flat).
    malloc_trim(0);
    const struct mallinfo2 heap = mallinfo2();
    const auto [anon_kb, file_kb] = resident_kb();
    spdlog::info(
        "memory after the restart: {} kB in use, {} kB free in the heap, {} kB mapped; resident {} "
        "kB anonymous, {} kB file-backed",
        heap.uordblks / 1024, heap.fordblks / 1024, heap.hblkhd / 1024, anon_kb, file_kb);
    // Not plain false: a SIGTERM between the check above and here would be
    // lost. (The handler sets quit first, then stop.)
    control.stop = quit.load();
  }
  sd_notify(0, "STOPPING=1");
  {
    std::lock_guard lock(portrait_mutex);
    portrait.reset();
  }
  close_sinks(running.parts.sinks);
  log_preview(preview.get());
  spdlog::info("stopped");
  return kExitOk;
}

int run_track_image(const TrackImageArgs& args) {
  const std::optional<Config> config = config_or_report(args.config_path);
  if (!config) return kExitUsage;
  auto face_tracker = create_tracker_or_report(*config);
  if (!face_tracker) return kExitFailure;
  int status = kExitOk;
  for (const auto& path : args.images) {
    if (stop_requested()) break;  // every line printed is whole
    auto gray = read_gray_image(path);
    if (!gray.ok()) {
      print_error(gray.error().message);
      status = kExitFailure;
      continue;
    }
    nlohmann::json faces = nlohmann::json::array();
    for (const auto& face : face_tracker->find_faces(
             gray.value(), args.assume_face ? tracker::StillFraming::kCropIsTheFace
                                            : tracker::StillFraming::kFindFaces))
      faces.push_back(face_json(face));
    std::cout << nlohmann::json{{"file", path}, {"faces", std::move(faces)}}.dump() << '\n';
  }
  return status;
}

int run_track_video(const TrackVideoArgs& args) {
  const std::optional<Config> config = config_or_report(args.config_path);
  if (!config) return kExitUsage;
  auto source = io::open_file_source(args.input, io::FileSourceOptions{.require_complete = true});
  if (!source.ok()) {
    print_error(source.error().message);
    return kExitFailure;
  }
  auto face_tracker = create_tracker_or_report(*config);
  if (!face_tracker) return kExitFailure;
  const io::SourceInfo& info = source.value()->info();
  io::FramePool pool(2, io::bgr24_frame_bytes(info.width_px, info.height_px));
  cv::Mat gray;
  for (;;) {
    if (stop_requested()) break;  // every line printed is whole
    auto read = source.value()->read(pool);
    if (!read.ok()) {
      print_error(read.error().message);
      return kExitFailure;
    }
    if (!read.value()) break;
    const io::Frame& frame = *read.value();
    const cv::Mat bgr(frame.height_px, frame.width_px, CV_8UC3, frame.pixels.data(),
                      static_cast<std::size_t>(frame.stride_bytes));
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    const auto state = face_tracker->track(gray, frame.capture_time_us, frame.sequence);
    std::cout << frame_json(state).dump() << '\n';
  }
  std::cout.flush();
  return kExitOk;
}

int run_render(const RenderArgs& args) {
  if (args.out_path.empty() == args.sheet_path.empty()) {
    print_error("render: give --out FILE.png or --sheet FILE.png");
    return kExitUsage;
  }
  // Checked before anything is drawn: OpenCV throws on a name it has no
  // writer for.
  const bool sheet = !args.sheet_path.empty();
  const std::string& image_path = sheet ? args.sheet_path : args.out_path;
  if (!cv::haveImageWriter(image_path)) {
    print_error(std::string(sheet ? "--sheet " : "--out ") + image_path +
                ": no image format for this file name (give it an extension, e.g. .png)");
    return kExitUsage;
  }
  // A bare name is one of the shipped rigs, as in the config's avatar.rig.
  const std::string rig_path = rig_file(args.rig.empty() ? "kid" : args.rig);
  auto rig = avatar::load_rig(rig_path);
  if (!rig.ok()) {
    print_error(rig.error().message);
    return kExitFailure;
  }
  avatar::RigParams params;
  for (const auto& assignment : args.params) {
    const auto eq = assignment.find('=');
    double value = 0;
    const char* begin = assignment.data() + (eq == std::string::npos ? 0 : eq + 1);
    const char* end = assignment.data() + assignment.size();
    auto parsed = std::from_chars(begin, end, value);
    if (eq == std::string::npos || parsed.ec != std::errc() || parsed.ptr != end) {
      print_error("--param " + assignment + ": expected NAME=NUMBER");
      return kExitUsage;
    }
    auto applied = avatar::apply_param(params, assignment.substr(0, eq), value, &rig.value());
    if (!applied.ok()) {
      print_error("--param " + assignment + ": " + applied.error().message);
      return kExitUsage;
    }
    params = applied.value();
  }
  avatar::RenderSettings settings;
  settings.width_px = args.width_px;
  settings.height_px = args.height_px;
  settings.rig_path = rig_path;
  auto write_png = [](const std::string& path, const std::uint8_t* rgba_data, int width_px,
                      int height_px, std::size_t stride_bytes) {
    // Stopped while drawing: nothing is written, rather than half an image.
    if (stop_requested()) return kExitFailure;
    const cv::Mat rgba(height_px, width_px, CV_8UC4, const_cast<std::uint8_t*>(rgba_data),
                       stride_bytes);
    cv::Mat bgra;
    cv::cvtColor(rgba, bgra, cv::COLOR_RGBA2BGRA);
    bool written = false;
    std::string why = "cannot write the image";
    try {
      const PartialOutput unfinished(path);  // a forced stop leaves no half image
      written = cv::imwrite(path, bgra);
    } catch (const cv::Exception& e) {
      why += " (" + e.msg + ")";
    }
    if (!written) {
      print_error(path + ": " + why);
      return kExitFailure;
    }
    return kExitOk;
  };
  if (!args.sheet_path.empty()) {
    auto sheet = avatar::render_sheet(settings);
    if (!sheet.ok()) {
      print_error(sheet.error().message);
      return kExitFailure;
    }
    auto& image = sheet.value();
    cv::Mat rgba(image.height_px, image.width_px, CV_8UC4, image.rgba.data());
    label_sheet(rgba, image.cells, settings.width_px, settings.height_px);
    return write_png(args.sheet_path, image.rgba.data(), image.width_px, image.height_px,
                     static_cast<std::size_t>(image.width_px) * 4);
  }
  auto renderer = avatar::Renderer::create(settings, std::move(rig).value());
  if (!renderer.ok()) {
    print_error(renderer.error().message);
    return kExitFailure;
  }
  const ImageView image = renderer.value()->render(params);
  return write_png(args.out_path, image.data, image.width_px, image.height_px,
                   static_cast<std::size_t>(image.stride_bytes));
}

int run_train_pose(const TrainPoseArgs& args) {
  // Landmarks only: the pose model being written is not loaded.
  tracker::TrackerSettings settings = tracker_settings(default_config().tracker);
  settings.pose_model_path.clear();
  auto samples = genki_pose_samples(args.data_dir, settings);
  if (!samples.ok()) {
    print_error(samples.error().message);
    return kExitFailure;
  }
  std::string description =
      "GENKI-4K " + args.data_dir + " (" + std::to_string(samples->size()) +
      " crops, carry-overs dropped, held out: duplicate groups whose first file number is a "
      "multiple of 5)";
  if (!args.video_dir.empty()) {
    auto clips = clm_pose_samples(args.video_dir, settings);
    if (!clips.ok()) {
      print_error(clips.error().message);
      return kExitFailure;
    }
    description += " + CLM-framework references of the clips in " + args.video_dir + " (" +
                   std::to_string(clips->size()) + " trusted frames, view-relative)";
    samples->insert(samples->end(), clips->begin(), clips->end());
  }
  description += "; dlib 68-point landmarks; each ratio regressed on its angle";
  const auto trained = tracker::train_pose_model(*samples, description, args.out_path);
  if (!trained.ok()) {
    print_error(trained.error().message);
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace toonface::daemon
