// The pipeline's threads: capture -> track -> render loop -> (output) -> sinks.
//
//   capture thread   FrameSource::read  --Frame-->      [frame slot]
//   track thread     FaceTracker::track --FaceState-->  [state slot]
//   render loop      Mapper -> Renderer (the caller's thread) -> file/RTP sinks
//                      realtime: --RGBA copy--> [rendered slot]
//   output thread    (realtime) the fixed-rate sinks (v4l2loopback) at the
//                    output rate, repeating the newest frame
//
// Live (Pacing::kRealtime): the slots overwrite and count drops, the render
// loop ticks from a monotonic clock at the output rate and skips the ticks
// it is late for, so a slow stage never stalls capture (file and RTP sinks
// see the skipped ticks as pts gaps); an output thread writes to the
// fixed-rate sinks (a virtual camera) at the output rate, repeating the
// newest rendered frame when the renderer is late
// (daemon/pipeline_output.hpp), so what a camera reader gets stays at the
// configured rate.
// Replay as fast as possible (Pacing::kAsFastAsPossible): the slots are
// lossless and output tick k shows the newest face state whose capture time
// is <= k / fps, so the result is the same as a real-time run, frame for frame.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "avatar/mapper.hpp"
#include "avatar/renderer.hpp"
#include "common/result.hpp"
#include "daemon/io/sink.hpp"
#include "daemon/io/source.hpp"
#include "daemon/stage_timer.hpp"
#include "tracker/face_tracker.hpp"

namespace toonface::daemon {

enum class Pacing { kRealtime, kAsFastAsPossible };

// Opens (or reopens) the source; called on the capture thread after a loss.
using SourceOpener = std::function<Result<std::unique_ptr<io::FrameSource>>()>;

struct PipelineParts {
  // Already open; or, with PipelineOptions::keep_alive and `reopen`, null:
  // a camera not there yet, opened by the capture thread when it appears.
  std::unique_ptr<io::FrameSource> source;
  SourceOpener reopen;  // may be empty: then a lost source ends the run
  std::unique_ptr<tracker::FaceTracker> tracker;
  std::unique_ptr<avatar::Renderer> renderer;  // created on the thread that calls run()
  std::vector<std::unique_ptr<io::FrameSink>> sinks;
};

struct PipelineOptions {
  Pacing pacing = Pacing::kRealtime;
  int output_fps = 30;
  // Reopen the source after it fails (the daemon); otherwise a source's
  // error or end ends the run (replay).
  bool keep_alive = false;
  // With keep_alive: also reopen it when it ends (a file with input.loop);
  // otherwise its end ends the run.
  bool restart_at_end = true;
  int reopen_interval_ms = 1000;
  // Added to the pts of every frame the render loop writes (tick k at
  // pts_origin_us + k / fps): a daemon whose restarted pipeline writes on
  // to the sinks of the previous one continues their clock.
  std::int64_t pts_origin_us = 0;
  avatar::MapperSettings mapper;
  // Called on the render loop with every rendered frame, before the sinks
  // (the --preview window). Must return quickly and never wait: the view is
  // valid only during the call.
  std::function<void(const ImageView&)> frame_tap;
  // Called on the track thread with every analysed frame's state, before
  // the render loop sees it (run --track-log). Must return quickly and not
  // throw: it runs between two camera frames.
  std::function<void(const tracker::FaceState&)> state_tap;
  // Called on the track thread with every analysed frame (BGR, valid only
  // during the call) and its state, after state_tap (the portrait builder's
  // candidates). The same rules: quick, never waits, does not throw.
  std::function<void(const cv::Mat& bgr, const tracker::FaceState&)> analysed_tap;
  // A rig handed over through PipelineControl::pending_rig fades in over
  // this many ticks.
  int rig_fade_ticks = 15;
};

// Shared between the render loop and whoever steers it (signal handling).
struct PipelineControl {
  std::atomic<bool> stop{false};
  // Bumped to ask for a new calibration of the user's rest (SIGUSR1): the
  // track thread and the render loop each act once per bump.
  std::atomic<std::uint64_t> recalibrations{0};
  // A new mapper setting to apply at the next tick (config reload).
  std::mutex mutex;
  std::optional<avatar::MapperSettings> pending_mapper;
  // A rig to draw from the next tick on (the portrait, once built), faded
  // in over PipelineOptions::rig_fade_ticks. Any thread may set it.
  std::optional<avatar::Rig> pending_rig;
};

struct PipelineReport {
  std::uint64_t frames_captured = 0;
  std::uint64_t frames_dropped_slot = 0;       // overwritten before the tracker took them
  std::uint64_t frames_dropped_no_buffer = 0;  // pool exhausted
  std::uint64_t frames_analysed = 0;
  std::uint64_t frames_tracked = 0;
  std::uint64_t frames_track_failed = 0;  // the tracker threw; counted as not tracked
  std::uint64_t frames_rendered = 0;
  std::uint64_t late_ticks = 0;  // realtime: render ticks skipped because the loop fell behind
  // Frames handed to the sinks: one per rendered frame, or, live with a
  // fixed-rate sink (FrameSink::wants_fixed_rate, a v4l2loopback camera),
  // one per output tick at the output rate (daemon/pipeline_output.hpp), of
  // which frames_repeated showed the previous frame again because the
  // renderer was late, and output_missed_ticks were skipped because the
  // output thread itself was.
  std::uint64_t frames_written = 0;
  std::uint64_t frames_repeated = 0;
  std::uint64_t output_missed_ticks = 0;
  double output_rate_fps = 0;               // writes per second, first write to last
  std::uint64_t output_slowest_second = 0;  // fewest writes in a whole second
  std::uint64_t output_full_seconds = 0;
  std::uint64_t sink_errors = 0;
  // Frames sinks accepted without passing on (FrameSink::dropped_frames: a
  // camera nobody reads, an encoder's pts collision), and rendered frames
  // the output thread never took (a renderer faster than the output rate).
  std::uint64_t sink_dropped = 0;
  std::uint64_t output_superseded = 0;
  std::uint64_t source_losses = 0;
  double wall_s = 0;
  double last_capture_time_s = 0;
  StageTimes decode, track, render, encode;
  // The error the source ended with (replay), if any.
  std::optional<Error> source_error;
};

// Called from the render loop after each tick, for tests and tools:
// (output tick index, rig parameters drawn, face state used).
using TickObserver =
    std::function<void(std::uint64_t, const avatar::RigParams&, const tracker::FaceState&)>;

// Runs the pipeline on the calling thread (the render loop) plus a capture
// and a track thread, until the source ends (keep_alive false) or
// control.stop is set. Requires parts.source (or keep_alive and
// parts.reopen), parts.tracker and parts.renderer. No exception leaves the
// capture and track threads: one from the source is an input error, one
// from the tracker a frame not tracked. One from the renderer, on the
// calling thread, stops and joins the threads and propagates. The sinks are
// closed (close_sinks, their failures counted in sink_errors) at the end.
PipelineReport run_pipeline(PipelineParts parts, const PipelineOptions& options,
                            PipelineControl& control, const TickObserver& observer = {});

// The same, for a caller that runs again with some of the parts (a daemon's
// restart on reload): the parts stay the caller's, and the sinks stay open.
// Guarantees, once it returns: parts.sinks holds the sinks in their order;
// parts.source is the source the capture thread ended with (null when it
// was lost and not reopened); the threads are joined. Sinks whose
// dropped_frames() count on from an earlier run are reported by the
// difference.
PipelineReport run_pipeline_keeping_parts(PipelineParts& parts, const PipelineOptions& options,
                                          PipelineControl& control,
                                          const TickObserver& observer = {});

// Closes every sink (files are finalized), logging each failure as one
// "output: ..." line, and empties the vector. Returns the failures.
std::uint64_t close_sinks(std::vector<std::unique_ptr<io::FrameSink>>& sinks);

// The mapper's input from the tracker's output.
avatar::Performance performance_of(const tracker::FaceState& state);

}  // namespace toonface::daemon
