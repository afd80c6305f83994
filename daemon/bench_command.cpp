// `toonface bench`: per-stage and end-to-end timings, on one core and on two.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "common/pinned_runs.hpp"
#include "daemon/assemble.hpp"
#include "daemon/clip_frames.hpp"
#include "daemon/commands.hpp"
#include "daemon/io/frame.hpp"
#include "daemon/io/source.hpp"
#include "daemon/logging.hpp"
#include "daemon/signals.hpp"
#include "tracker/acquisition_worker.hpp"
#include "tracker/face_search.hpp"

namespace toonface::daemon {
namespace {

namespace fs = std::filesystem;

void print_stage(const char* name, const StageTimes& times) {
  std::printf("  %-10s %9.2f %9.2f %7zu\n", name, times.median_ms(), times.p99_ms(), times.count());
}

// The track thread's cost per frame (grey conversion + track(), less any
// wait for the detector's worker) on the clip scaled to the sizes webcams
// deliver: what decides whether 720p and 1080p stay real time.
struct SizeCost {
  cv::Size size;
  StageTimes per_frame;
  int tracked = 0, frames = 0;
  StageTimes search_nobody;  // the worker's whole search on a frame without a face
};
Result<std::vector<SizeCost>> cost_by_size(const std::string& clip, const Config& config) {
  auto frames = read_clip(clip, ClipPixels::kGreyAndBgr);
  if (!frames.ok()) return frames.error();
  const std::vector<cv::Mat>& bgr_frames = frames->bgr;
  const std::vector<std::int64_t>& time_us = frames->time_us;
  std::vector<SizeCost> costs;
  for (const cv::Size size : {cv::Size(640, 480), cv::Size(1280, 720), cv::Size(1920, 1080)}) {
    auto face_tracker = tracker::FaceTracker::create(tracker_settings(config.tracker));
    if (!face_tracker.ok()) return face_tracker.error();
    SizeCost cost{size, {}, 0, 0, {}};
    cv::Mat bgr, gray;
    for (size_t i = 0; i < bgr_frames.size(); ++i) {
      if (stop_requested()) return costs;  // the caller stops too
      cv::resize(bgr_frames[i], bgr, size, 0, 0, cv::INTER_LINEAR);
      const auto start = std::chrono::steady_clock::now();
      cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
      cost.tracked += (*face_tracker)->track(gray, time_us[i], i).tracked;
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count();
      cost.per_frame.add_ms(ms - (*face_tracker)->last_timing().wait_ms);
      ++cost.frames;
    }
    // What min_face_px costs: the search runs every pass while nobody is
    // found. HOG's cost does not depend on the picture, so smoothed noise
    // stands for an empty room.
    cv::Mat nobody(size, CV_8UC1);
    cv::randu(nobody, 0, 255);
    cv::GaussianBlur(nobody, nobody, cv::Size(0, 0), 3);
    tracker::FaceSearch search;
    const std::vector<tracker::ScanPass> passes =
        tracker::search_passes(size, config.tracker.min_face_px);
    for (int run = 0; run < 3; ++run) {
      const auto start = std::chrono::steady_clock::now();
      (void)search.run(nobody, passes, true, tracker::AcquisitionWorker::kWeakScore);
      cost.search_nobody.add_ms(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count());
    }
    costs.push_back(std::move(cost));
  }
  return costs;
}

// A private folder for the encode stage's file: mkdtemp's name (never one
// planted before, never through a symlink), mode 0700.
Result<fs::path> make_private_dir() {
  std::error_code ec;
  const fs::path base = fs::temp_directory_path(ec);
  if (ec) return Error{"cannot find a temporary folder: " + ec.message()};
  std::string pattern = (base / "toonface-bench-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr)
    return Error{pattern + ": cannot create the folder: " + std::strerror(errno)};
  return fs::path(pattern);
}

}  // namespace

int run_bench(const BenchArgs& args) {
  // The folder made here, removed on every return; with a signal's forced
  // stop too (signals.hpp).
  struct RemoveMadeDir {
    fs::path dir;
    ~RemoveMadeDir() {
      std::error_code ignored;
      if (!dir.empty()) fs::remove_all(dir, ignored);
    }
  } remove_made_dir;
  BenchArgs with_dir = args;
  if (args.sink_dir.empty()) {
    auto made = make_private_dir();
    if (!made.ok()) {
      print_error(made.error().message);
      return kExitFailure;
    }
    remove_made_dir.dir = made.value();
    with_dir.sink_dir = made.value().string();
  }
  const PartialOutput unfinished(remove_made_dir.dir);
  if (args.cores == 0) {
    // Each core count in a child of its own, pinned; a stop goes on to the
    // running child, which the signal ends (common/pinned_runs.hpp).
    const OnStop stop_children([] { stop_pinned_runs(stop_exit_code() - 128); });
    const int code = run_pinned([&](int cores) {
      BenchArgs pinned = with_dir;
      pinned.cores = cores;
      return run_bench(pinned);
    });
    return stop_requested() ? stop_exit_code() : code;
  }
  set_log_level("warn");

  Config config = default_config();
  config.input.source = args.input;
  const fs::path dir = with_dir.sink_dir;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    print_error(dir.string() + ": cannot create the folder (" + ec.message() + ")");
    return kExitFailure;
  }
  config.output.targets = {(dir / "bench.mp4").string()};
  auto validated = validate_config(config, "bench");
  if (!validated.ok()) {
    print_error(validated.error().message);
    return kExitUsage;
  }
  config = validated.value().config;

  // Stage by stage, sequentially, each frame through every stage.
  auto parts = assemble_pipeline(config, io::FileSourceOptions{});
  if (!parts.ok()) {
    print_error(parts.error().message);
    return kExitFailure;
  }
  PipelineParts& p = parts.value();
  const io::SourceInfo info = p.source->info();
  io::FramePool pool(2, io::bgr24_frame_bytes(info.width_px, info.height_px));
  StageTimes decode, detect, flow, landmarks, estimate, track, render, encode;
  avatar::Mapper mapper(mapper_settings(config.avatar));
  cv::Mat gray;
  std::uint64_t frames = 0;
  for (;;) {
    // A stop ends the bench here; the folder goes with remove_made_dir.
    if (stop_requested()) return stop_exit_code();
    const auto t0 = std::chrono::steady_clock::now();
    auto read = p.source->read(pool);
    if (!read.ok()) {
      print_error(read.error().message);
      return kExitFailure;
    }
    if (!read.value()) break;
    decode.add_ms(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    const io::Frame& frame = *read.value();
    const cv::Mat bgr(frame.height_px, frame.width_px, CV_8UC3, frame.pixels.data(),
                      static_cast<std::size_t>(frame.stride_bytes));
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    const auto track_start = std::chrono::steady_clock::now();
    const auto state = p.tracker->track(gray, frame.capture_time_us, frame.sequence);
    track.add_ms(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - track_start)
            .count());
    const tracker::TrackTiming timing = p.tracker->last_timing();
    // The detector runs in the tracker's worker, only to acquire a face.
    if (timing.detect_ms > 0) detect.add_ms(timing.detect_ms);
    if (timing.flow_ms > 0) flow.add_ms(timing.flow_ms);
    landmarks.add_ms(timing.landmarks_ms);
    estimate.add_ms(timing.estimate_ms);
    const auto params = mapper.update(performance_of(state), 1.0 / config.output.fps);
    ImageView image;
    {
      ScopedTimer timer(&render);
      image = p.renderer->render(params);
    }
    {
      ScopedTimer timer(&encode);
      (void)p.sinks.front()->write(image,
                                   static_cast<std::int64_t>(frames) * 1000000 / config.output.fps);
    }
    ++frames;
  }
  (void)p.sinks.front()->close();
  const std::string gl = p.renderer->gl_renderer();
  parts = Error{"consumed"};  // release the GL context and sinks before the next run

  // End to end: the real threaded pipeline, replay as fast as possible.
  auto e2e_parts = assemble_pipeline(config, io::FileSourceOptions{});
  if (!e2e_parts.ok()) {
    print_error(e2e_parts.error().message);
    return kExitFailure;
  }
  PipelineOptions options;
  options.pacing = Pacing::kAsFastAsPossible;
  options.output_fps = config.output.fps;
  options.mapper = mapper_settings(config.avatar);
  PipelineControl control;
  PipelineReport report;
  {
    const OnStop stop_pipeline([&] { control.stop = true; });
    report = run_pipeline(std::move(e2e_parts.value()), options, control);
  }
  if (stop_requested()) return stop_exit_code();

  std::printf("toonface bench: %s (%s)\n", args.input.c_str(), info.description.c_str());
  std::printf("machine: %s, pinned to %d core(s) of %ld; renderer %s\n", cpu_model().c_str(),
              args.cores, sysconf(_SC_NPROCESSORS_ONLN), gl.c_str());
  std::printf("  %-10s %9s %9s %7s\n", "stage", "median_ms", "p99_ms", "samples");
  print_stage("decode", decode);
  print_stage("detect", detect);
  print_stage("flow", flow);
  print_stage("landmarks", landmarks);
  print_stage("estimate", estimate);
  print_stage("track", track);  // the whole track() call
  print_stage("render", render);
  print_stage("encode", encode);
  auto by_size = cost_by_size(args.input, config);
  if (stop_requested()) return stop_exit_code();
  if (!by_size.ok()) {
    std::fprintf(stderr, "toonface: %s\n", by_size.error().message.c_str());
    return kExitFailure;
  }
  std::printf("  track thread per frame (grey + track(), the detector's worker not waited for):\n");
  for (const SizeCost& c : by_size.value())
    std::printf(
        "  %4dx%-4d  median %.2f ms, p99 %.2f ms (tracked %d/%d); the face search with nobody "
        "there (min_face_px %.0f): %.0f ms, median of 3\n",
        c.size.width, c.size.height, c.per_frame.median_ms(), c.per_frame.p99_ms(), c.tracked,
        c.frames, config.tracker.min_face_px, c.search_nobody.median_ms());
  std::printf(
      "  end-to-end: %llu source frames -> %llu output frames in %.2f s: %.1f output fps "
      "(%.1f source fps)\n\n",
      static_cast<unsigned long long>(report.frames_captured),
      static_cast<unsigned long long>(report.frames_rendered), report.wall_s,
      static_cast<double>(report.frames_rendered) / report.wall_s,
      static_cast<double>(report.frames_captured) / report.wall_s);
  return kExitOk;
}

}  // namespace toonface::daemon
