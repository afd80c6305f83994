#include "daemon/pipeline.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <exception>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "daemon/latest_slot.hpp"
#include "daemon/pipeline_output.hpp"

namespace toonface::daemon {
namespace {

using Clock = std::chrono::steady_clock;

// What the capture thread tells the render loop about the stream's end.
struct StreamEnd {
  std::atomic<bool> ended{false};
  std::atomic<std::int64_t> end_time_us{0};  // last frame time + one frame interval
};

struct CaptureResult {
  std::uint64_t captured = 0;
  std::uint64_t no_buffer = 0;
  std::uint64_t losses = 0;
  double last_capture_time_s = 0;
  StageTimes decode;
  std::optional<Error> error;
};

// Frames are BGR24 at the source size; a few in flight (slot, tracker, one
// being filled) plus slack.
constexpr int kPoolFrames = 6;

// Sleeps `ms`, or less when the pipeline is stopped meanwhile: a stop must
// not wait out a reopen interval of seconds.
void sleep_unless_stopped(int ms, const PipelineControl& control) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
  while (!control.stop.load()) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= until) return;
    std::this_thread::sleep_for(
        std::min<std::chrono::steady_clock::duration>(until - now, std::chrono::milliseconds(20)));
  }
}

// `source` may be null (keep_alive with an opener: the camera is not there
// yet, and the caller said so): then it is opened first, every
// reopen_interval_ms. Whatever source is open at the end stays in `source`.
void capture_loop(std::unique_ptr<io::FrameSource>& source, const SourceOpener& reopen,
                  const PipelineOptions& options, PipelineControl& control,
                  LatestSlot<io::Frame>& frames, StreamEnd& end, CaptureResult& result) {
  auto make_pool = [](const io::SourceInfo& info) {
    return std::make_unique<io::FramePool>(kPoolFrames,
                                           io::bgr24_frame_bytes(info.width_px, info.height_px));
  };
  std::unique_ptr<io::FramePool> pool;
  // Frame times keep rising across reopens, so the tracker and render loop
  // see one continuous clock.
  std::int64_t time_offset_us = 0;
  std::int64_t last_time_us = 0;
  // Likewise sequences: a source's own numbers (gaps mark frames it
  // dropped), shifted past the previous source's last frame.
  std::uint64_t sequence_offset = 0;
  std::uint64_t next_sequence = 0;
  double frame_interval_s = 1.0 / 30;
  std::uint64_t no_buffer_before = 0;
  // Set up for a source just opened (or the first one).
  auto start_source = [&](bool after_frames) {
    pool = make_pool(source->info());
    no_buffer_before = source->dropped_no_buffer();
    if (after_frames) {
      time_offset_us = last_time_us + static_cast<std::int64_t>(frame_interval_s * 1e6);
      sequence_offset = next_sequence;
    }
    if (source->info().fps > 0) frame_interval_s = 1.0 / source->info().fps;
  };
  bool clean_end = false;  // the source ended (a looping file), rather than failed
  if (source) start_source(false);

  while (!control.stop.load()) {
    if (!source) {
      // Keep-alive: reopen until it works or we are stopped. One log line
      // per loss (by the caller for a camera missing from the start), not
      // per attempt.
      if (!reopen) break;
      // A looping file starts again without waiting.
      if (!clean_end) sleep_unless_stopped(options.reopen_interval_ms, control);
      if (control.stop.load()) break;
      Result<std::unique_ptr<io::FrameSource>> reopened = [&] {
        try {
          return reopen();
        } catch (const std::exception& e) {
          return Result<std::unique_ptr<io::FrameSource>>(Error{e.what()});
        }
      }();
      if (reopened.ok()) {
        source = std::move(reopened.value());
        if (!clean_end)
          spdlog::info("{}: {}",
                       result.captured > 0 || result.losses > 0 ? "input back" : "input open",
                       source->info().description);
        start_source(result.captured > 0);
      } else if (clean_end) {
        spdlog::error("input cannot be reopened: {}", reopened.error().message);
        break;
      }
      continue;
    }
    Result<std::optional<io::Frame>> read = [&]() -> Result<std::optional<io::Frame>> {
      ScopedTimer timer(&result.decode);
      // A source reports its failures as errors; anything it throws (an
      // allocation, a library's own exception) is one too, and never leaves
      // this thread.
      try {
        return source->read(*pool);
      } catch (const std::exception& e) {
        return Error{source->info().description + ": " + e.what()};
      }
    }();
    if (read.ok() && read.value().has_value()) {
      io::Frame frame = std::move(*read.value());
      frame.capture_time_us += time_offset_us;
      frame.sequence += sequence_offset;
      next_sequence = frame.sequence + 1;
      last_time_us = frame.capture_time_us;
      ++result.captured;
      frames.publish(std::move(frame));
      continue;
    }
    result.no_buffer += source->dropped_no_buffer() - no_buffer_before;
    no_buffer_before = source->dropped_no_buffer();
    clean_end = read.ok();
    if (!clean_end) {
      if (!options.keep_alive) {
        result.error = read.error();
        break;
      }
      ++result.losses;
      spdlog::error("input lost: {}; showing the idle avatar and retrying every {} ms",
                    read.error().message, options.reopen_interval_ms);
    } else if (!options.keep_alive || !options.restart_at_end) {
      break;
    }
    source.reset();
  }
  if (source) result.no_buffer += source->dropped_no_buffer() - no_buffer_before;
  result.last_capture_time_s = static_cast<double>(last_time_us) / 1e6;
  end.end_time_us = last_time_us + static_cast<std::int64_t>(std::llround(frame_interval_s * 1e6));
  end.ended = true;
  frames.close();
}

struct TrackResult {
  std::uint64_t analysed = 0;
  std::uint64_t tracked = 0;
  std::uint64_t failed = 0;  // frames whose tracking threw
  StageTimes track;
};

void track_loop(tracker::FaceTracker& face_tracker, LatestSlot<io::Frame>& frames,
                LatestSlot<tracker::FaceState>& states, TrackResult& result,
                const PipelineOptions& options, const std::atomic<std::uint64_t>& recalibrations) {
  cv::Mat gray;
  std::uint64_t recalibrated = recalibrations.load();
  bool was_tracked = false;
  std::uint64_t tracked_run = 0;  // frames in the current track
  while (auto frame = frames.take()) {
    if (const std::uint64_t asked = recalibrations.load(); asked != recalibrated) {
      recalibrated = asked;
      face_tracker.recalibrate();
    }
    tracker::FaceState state;
    {
      ScopedTimer timer(&result.track);
      const cv::Mat bgr(frame->height_px, frame->width_px, CV_8UC3, frame->pixels.data(),
                        static_cast<std::size_t>(frame->stride_bytes));
      // A frame the tracker throws on counts as not tracked, and the next
      // frame is tracked as usual: the avatar keeps moving, and no
      // exception leaves this thread. Logged on the first such frame.
      try {
        cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
        state = face_tracker.track(gray, frame->capture_time_us, frame->sequence);
      } catch (const std::exception& e) {
        if (result.failed++ == 0)
          spdlog::error("tracker failed on frame {} ({}); such frames count as not tracked",
                        frame->sequence, e.what());
        state = tracker::FaceState{};
        state.capture_time_us = frame->capture_time_us;
        state.frame_sequence = frame->sequence;
      }
    }
    ++result.analysed;
    if (state.tracked) ++result.tracked;
    // Acquisitions and losses, not frames: what someone tuning the tracker
    // (min_face_px, min_confidence) wants to see at debug level.
    if (state.tracked && !was_tracked) {
      const tracker::TrackTiming timing = face_tracker.last_timing();
      const cv::Rect& box = state.face.box_px;
      spdlog::debug(
          "face found at frame {}: box {}x{} at ({}, {}), confidence {:.2f}; detector {:.1f} ms, "
          "waited {:.1f} ms for it",
          state.frame_sequence, box.width, box.height, box.x, box.y, state.confidence,
          timing.detect_ms, timing.wait_ms);
    } else if (!state.tracked && was_tracked) {
      spdlog::debug("face lost at frame {} after {} tracked frames", state.frame_sequence,
                    tracked_run);
    }
    tracked_run = state.tracked ? tracked_run + 1 : 0;
    was_tracked = state.tracked;
    if (options.state_tap) options.state_tap(state);
    if (options.analysed_tap) {
      const cv::Mat bgr(frame->height_px, frame->width_px, CV_8UC3, frame->pixels.data(),
                        static_cast<std::size_t>(frame->stride_bytes));
      options.analysed_tap(bgr, state);
    }
    // The frame's buffer goes back to the pool here, before we publish.
    frame.reset();
    states.publish(state);
  }
  states.close();
}

}  // namespace

avatar::Performance performance_of(const tracker::FaceState& state) {
  avatar::Performance p;
  p.tracked = state.tracked;
  p.sample = state.frame_sequence;  // lets the mapper interpolate between camera frames
  if (!state.tracked) return p;
  p.yaw_deg = state.face.pose.yaw_deg;
  p.pitch_deg = state.face.pose.pitch_deg;
  p.roll_deg = state.face.pose.roll_deg;
  p.smile_pct = state.face.expression.smile_pct;
  p.eye_open_left = state.face.expression.eye_open_left;
  p.eye_open_right = state.face.expression.eye_open_right;
  p.mouth_open = state.face.expression.mouth_open;
  p.brow_left = state.face.expression.brow_raise_left;
  p.brow_right = state.face.expression.brow_raise_right;
  return p;
}

std::uint64_t close_sinks(std::vector<std::unique_ptr<io::FrameSink>>& sinks) {
  std::uint64_t errors = 0;
  for (auto& sink : sinks) {
    if (const Status closed = sink->close(); !closed.ok()) {
      spdlog::error("output: {}", closed.error().message);
      ++errors;
    }
  }
  sinks.clear();
  return errors;
}

PipelineReport run_pipeline(PipelineParts parts, const PipelineOptions& options,
                            PipelineControl& control, const TickObserver& observer) {
  PipelineReport report = run_pipeline_keeping_parts(parts, options, control, observer);
  report.sink_errors += close_sinks(parts.sinks);
  return report;
}

PipelineReport run_pipeline_keeping_parts(PipelineParts& parts, const PipelineOptions& options,
                                          PipelineControl& control, const TickObserver& observer) {
  TOONFACE_CHECK(
      (parts.source || (options.keep_alive && parts.reopen)) && parts.tracker && parts.renderer,
      "run_pipeline needs a source (or, keeping alive, an opener), a tracker and a "
      "renderer");
  TOONFACE_CHECK(options.output_fps > 0, "output_fps must be positive");
  const Handoff handoff =
      options.pacing == Pacing::kRealtime ? Handoff::kOverwrite : Handoff::kLossless;
  LatestSlot<io::Frame> frames(handoff);
  LatestSlot<tracker::FaceState> states(handoff);
  StreamEnd end;
  CaptureResult capture;
  TrackResult track;
  PipelineReport report;
  const auto start = Clock::now();

  std::jthread capture_thread(
      [&] { capture_loop(parts.source, parts.reopen, options, control, frames, end, capture); });
  std::jthread track_thread(
      [&] { track_loop(*parts.tracker, frames, states, track, options, control.recalibrations); });

  avatar::Mapper mapper(options.mapper);
  std::uint64_t mapper_recalibrated = control.recalibrations.load();
  const double period_s = 1.0 / options.output_fps;
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_s));
  // Live, a sink that carries no timestamps its reader trusts (a
  // v4l2loopback camera) is written at the output rate by the output
  // thread; the others (files, RTP) stay on the render loop, where a late
  // frame shows as a pts gap that players fill with the previous frame.
  // They go back into parts.sinks, in their order, at the end.
  std::vector<std::unique_ptr<io::FrameSink>> direct_sinks, paced_sinks;
  std::vector<bool> sink_is_paced;
  std::uint64_t dropped_before = 0;  // a sink kept from an earlier run counts on
  for (auto& sink : parts.sinks) {
    dropped_before += sink->dropped_frames();
    sink_is_paced.push_back(options.pacing == Pacing::kRealtime && sink->wants_fixed_rate());
    (sink_is_paced.back() ? paced_sinks : direct_sinks).push_back(std::move(sink));
  }
  parts.sinks.clear();
  SinkSet sinks(direct_sinks);
  SinkSet paced(paced_sinks);

  tracker::FaceState current;  // not tracked until the first state arrives
  std::optional<tracker::FaceState> pending;
  bool states_done = false;
  auto next_state_blocking = [&] {
    if (states_done) return;
    pending = states.take();
    if (!pending) states_done = true;
  };
  if (options.pacing == Pacing::kAsFastAsPossible) next_state_blocking();

  // Realtime: tick k is due at loop_start + k * period. A loop that falls
  // behind skips the ticks it missed rather than bursting, so output
  // timestamps keep following the clock (the gap shows as a dropped frame).
  const auto loop_start = Clock::now();
  // The fixed-rate sinks belong to the output thread, which writes at the
  // output rate and repeats the newest frame when the renderer is late
  // (daemon/pipeline_output.hpp). As fast as possible there are none: the
  // render loop writes every frame itself, so the output follows the
  // source frame for frame.
  const bool paced_output = !paced_sinks.empty();
  OutputWriter output(options.output_fps, loop_start);
  OutputReport output_report;
  std::atomic<bool> output_failed{false};
  std::jthread output_thread;
  if (paced_output) {
    output_thread = std::jthread([&] {
      try {
        output_report = output.run(paced);
      } catch (const std::exception& e) {
        spdlog::critical("output thread stopped: {}", e.what());
        output_failed = true;
      }
    });
  }
  // Should the render loop throw, the threads are stopped before the
  // exception leaves and the threads above are joined: closed slots release a
  // capture or track thread waiting to hand over a frame. (Idempotent: the
  // normal end below does the same first.)
  struct StopThreads {
    PipelineControl& control;
    OutputWriter& output;
    LatestSlot<io::Frame>& frames;
    LatestSlot<tracker::FaceState>& states;
    ~StopThreads() {
      control.stop = true;
      output.close();
      frames.close();
      states.close();
    }
  } stop_threads{control, output, frames, states};

  std::uint64_t ticks_advanced = 1;  // since the previous tick, for the mapper
  for (std::uint64_t tick = 0;; tick += ticks_advanced) {
    const auto tick_time_us = static_cast<std::int64_t>(
        std::llround(static_cast<double>(tick) * 1e6 / options.output_fps));
    if (options.pacing == Pacing::kAsFastAsPossible) {
      while (pending && pending->capture_time_us <= tick_time_us) {
        current = *pending;
        next_state_blocking();
      }
      if (states_done && tick_time_us >= end.end_time_us.load()) break;
      if (control.stop.load()) break;
    } else {
      std::this_thread::sleep_until(loop_start + static_cast<std::int64_t>(tick) * period);
      if (control.stop.load()) break;
      while (auto state = states.try_take()) current = *state;
      if (states.closed_and_empty() && end.ended.load() &&
          (!options.keep_alive || !options.restart_at_end) &&
          tick_time_us >= end.end_time_us.load())
        break;
    }

    std::optional<avatar::Rig> next_rig;
    {
      std::lock_guard lock(control.mutex);
      if (control.pending_mapper) {
        mapper.set_settings(*control.pending_mapper);
        control.pending_mapper.reset();
      }
      next_rig.swap(control.pending_rig);
    }
    if (next_rig) parts.renderer->replace_rig(std::move(*next_rig), options.rig_fade_ticks);
    if (const std::uint64_t asked = control.recalibrations.load(); asked != mapper_recalibrated) {
      mapper_recalibrated = asked;
      mapper.recalibrate();
    }
    const avatar::RigParams params =
        mapper.update(performance_of(current), period_s * static_cast<double>(ticks_advanced));
    ImageView image;
    {
      ScopedTimer timer(&report.render);
      image = parts.renderer->render(params);
    }
    if (options.frame_tap) options.frame_tap(image);
    if (paced_output) {
      output.publish(image);
      if (output_failed.load()) break;
    }
    if (!direct_sinks.empty()) {
      ScopedTimer timer(&report.encode);
      report.sink_errors +=
          sinks.write(image, options.pts_origin_us + tick_time_us, /*repeat=*/false);
    }
    ++report.frames_rendered;
    if (observer) observer(tick, params, current);

    ticks_advanced = 1;
    if (options.pacing == Pacing::kRealtime) {
      const auto due = static_cast<std::uint64_t>((Clock::now() - loop_start) / period);
      if (due > tick + 1) {
        ticks_advanced = due - tick;
        report.late_ticks += ticks_advanced - 1;
      }
    }
  }

  control.stop = true;
  output.close();
  if (output_thread.joinable()) output_thread.join();
  frames.close();
  states.close();
  capture_thread.join();
  track_thread.join();
  report.frames_written = report.frames_rendered;
  if (paced_output) {
    report.frames_written = output_report.written;
    report.frames_repeated = output_report.repeated;
    report.output_missed_ticks = output_report.missed;
    report.output_rate_fps = output_report.rate_fps();
    report.output_slowest_second = output_report.slowest_second;
    report.output_full_seconds = output_report.full_seconds;
    report.sink_errors += output_report.sink_errors;
    spdlog::info(
        "output: written {} at {:.2f} fps over {:.2f} s (slowest whole second {} of {}, "
        "second {}), repeated {} (renderer late), missed ticks {}",
        output_report.written, output_report.rate_fps(), output_report.active_s,
        output_report.slowest_second, output_report.full_seconds,
        output_report.slowest_second_index + 1, output_report.repeated, output_report.missed);
  }
  report.output_superseded = output.superseded();
  std::size_t next_direct = 0, next_paced = 0;
  for (const bool paced : sink_is_paced)
    parts.sinks.push_back(
        std::move(paced ? paced_sinks[next_paced++] : direct_sinks[next_direct++]));
  for (const auto& sink : parts.sinks) report.sink_dropped += sink->dropped_frames();
  report.sink_dropped -= dropped_before;

  report.frames_captured = capture.captured;
  report.frames_dropped_slot = frames.dropped();
  report.frames_dropped_no_buffer = capture.no_buffer;
  report.source_losses = capture.losses;
  report.frames_analysed = track.analysed;
  report.frames_tracked = track.tracked;
  report.frames_track_failed = track.failed;
  report.last_capture_time_s = capture.last_capture_time_s;
  report.decode = std::move(capture.decode);
  report.track = std::move(track.track);
  report.source_error = std::move(capture.error);
  report.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

}  // namespace toonface::daemon
