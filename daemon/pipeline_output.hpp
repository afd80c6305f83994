// The live pipeline's output stage: writes to every sink at the configured
// frame rate, whatever the renderer manages (what OBS's virtual camera does).
//
//   render loop   Renderer -> OutputWriter::publish   --copy-->  [rendered slot]
//   output thread OutputWriter::run: one write per output tick to every sink,
//                 the newest rendered frame (taken and converted between
//                 ticks), or the previous one again ("repeated") when the
//                 renderer has nothing new
//
// Video-call programs (Chrome, Zoom) expect a camera at a steady rate; a
// renderer that falls behind (a slow GPU, emulation) must show as a frozen
// picture, not as a camera that slows down or stutters. The rendered slot
// is a LatestSlot in overwrite mode and the frames' buffers are recycled
// through a second one, so neither thread waits for the other.
//
// Output tick k is due at origin + (k + 1/2) / fps, half a period after the
// render loop's tick k, so a renderer that keeps up has its frame k ready
// for output tick k and no frame is repeated or skipped by jitter; pts is
// k / fps, the same clock as the render loop's. Header-only: the pipeline's
// sanitizer tests build daemon/pipeline.cpp from its own sources.
//
// Thread-safe as laid out: publish() and close() on the render loop, run()
// on one output thread; the sinks belong to run() until it returns. No
// exception leaves run(): sinks report failures as Status.
#pragma once

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

#include "common/image.hpp"
#include "daemon/io/sink.hpp"
#include "daemon/latest_slot.hpp"

namespace toonface::daemon {

// Every sink of a run; logs a failing sink once per failing streak and
// its recovery. Used by one thread at a time.
class SinkSet {
 public:
  explicit SinkSet(std::vector<std::unique_ptr<io::FrameSink>>& sinks)
      : sinks_(sinks), failing_(sinks.size(), false) {}

  // The frame the next write() gets, ahead of its tick (FrameSink::prepare).
  void prepare(const ImageView& image) {
    for (auto& sink : sinks_) sink->prepare(image);
  }

  // repeat: the same picture as the previous call (a sink may reuse its
  // converted copy). Returns the number of sinks that failed.
  std::uint64_t write(const ImageView& image, std::int64_t pts_us, bool repeat) {
    std::uint64_t errors = 0;
    for (std::size_t i = 0; i < sinks_.size(); ++i) {
      const Status written =
          repeat ? sinks_[i]->repeat(image, pts_us) : sinks_[i]->write(image, pts_us);
      if (!written.ok()) {
        ++errors;
        if (!failing_[i]) spdlog::error("output: {}", written.error().message);
      } else if (failing_[i]) {
        spdlog::info("output {} recovered", sinks_[i]->describe());
      }
      failing_[i] = !written.ok();
    }
    return errors;
  }

 private:
  std::vector<std::unique_ptr<io::FrameSink>>& sinks_;
  std::vector<bool> failing_;
};

struct OutputReport {
  std::uint64_t written = 0;   // output ticks written to the sinks (fresh + repeated)
  std::uint64_t repeated = 0;  // of those, the previous frame again (the renderer was late)
  std::uint64_t missed = 0;    // output ticks the output thread itself was too late for
  std::uint64_t sink_errors = 0;
  double active_s = 0;  // from the first write to the last
  // Fewest writes in any whole second since the first write (seconds
  // counted from the first write); full_seconds says how many there were.
  std::uint64_t slowest_second = 0;
  std::uint64_t slowest_second_index = 0;  // which one (0: the first after the first write)
  std::uint64_t full_seconds = 0;

  // Writes per second over the run (0 before two writes).
  double rate_fps() const { return active_s > 0 ? static_cast<double>(written - 1) / active_s : 0; }
};

class OutputWriter {
 public:
  using Clock = std::chrono::steady_clock;

  OutputWriter(int fps, Clock::time_point origin)
      : fps_(fps),
        origin_(origin),
        period_(
            std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / fps))),
        rendered_(Handoff::kOverwrite),
        spare_(Handoff::kOverwrite) {}

  // Render loop: hands over a copy of the frame (the view is only valid
  // during the renderer's call). Never waits.
  void publish(const ImageView& image) {
    Rendered frame;
    if (auto buffer = spare_.try_take()) frame.pixels = std::move(*buffer);
    const std::size_t row_bytes = static_cast<std::size_t>(image.width_px) * 4;
    frame.pixels.resize(row_bytes * static_cast<std::size_t>(image.height_px));
    for (int y = 0; y < image.height_px; ++y) {
      std::memcpy(frame.pixels.data() + row_bytes * static_cast<std::size_t>(y),
                  image.data + static_cast<std::ptrdiff_t>(image.stride_bytes) * y, row_bytes);
    }
    frame.width_px = image.width_px;
    frame.height_px = image.height_px;
    frame.format = image.format;
    rendered_.publish(std::move(frame));
  }

  // Render loop: no more frames; run() returns within one output period.
  void close() { rendered_.close(); }

  // Frames published but replaced before an output tick took them (a
  // renderer faster than the output rate).
  std::uint64_t superseded() const { return rendered_.dropped(); }

  // The output thread: waits for the first frame, then writes one frame per
  // output tick until close().
  OutputReport run(SinkSet& sinks) {
    OutputReport report;
    std::optional<Rendered> current = rendered_.take();
    if (!current) return report;
    // The latest output tick already due (late by less than a period, as
    // any tick may be), else tick 0: the first frame is written at once.
    const double since_origin = std::chrono::duration<double>(Clock::now() - origin_).count();
    auto tick = static_cast<std::int64_t>(std::floor(since_origin * fps_ - 0.5));
    if (tick < 0) tick = 0;
    // A frame is taken, and handed to the sinks to prepare (convert), right
    // after the write before its tick, in the slack until that tick: a slow
    // conversion (most of a write under emulation) then delays no write. A
    // frame reaches the sinks at the second output tick after it was
    // rendered at the latest.
    sinks.prepare(view_of(*current));
    bool fresh = true;
    Clock::time_point first_write{};
    Clock::time_point last_write{};
    std::uint64_t second_index = 0;
    std::uint64_t in_second = 0;
    for (;;) {
      std::this_thread::sleep_until(due(tick));
      const auto pts_us =
          static_cast<std::int64_t>(std::llround(static_cast<double>(tick) * 1e6 / fps_));
      report.sink_errors += sinks.write(view_of(*current), pts_us, !fresh);
      const Clock::time_point now = Clock::now();
      if (report.written == 0) first_write = now;
      last_write = now;
      ++report.written;
      if (!fresh) ++report.repeated;
      fresh = false;
      // Writes per whole second since the first; a second with none at
      // all (a stalled thread) counts as zero.
      const auto second = static_cast<std::uint64_t>((now - first_write) / std::chrono::seconds(1));
      while (second_index < second) {
        if (report.full_seconds == 0 || in_second < report.slowest_second) {
          report.slowest_second = in_second;
          report.slowest_second_index = second_index;
        }
        ++report.full_seconds;
        ++second_index;
        in_second = 0;
      }
      ++in_second;
      if (auto newer = rendered_.try_take()) {
        spare_.publish(std::move(current->pixels));
        current = std::move(newer);
        sinks.prepare(view_of(*current));
        fresh = true;
      } else if (rendered_.closed_and_empty()) {
        break;
      }
      // A write, a conversion or the thread's wake-up that took past the
      // next tick skips the ticks it missed rather than bursting.
      const auto next = static_cast<std::int64_t>(
          std::floor(std::chrono::duration<double>(Clock::now() - origin_).count() * fps_ - 0.5));
      if (next > tick + 1) {
        report.missed += static_cast<std::uint64_t>(next - tick - 1);
        tick = next;
      } else {
        ++tick;
      }
    }
    report.active_s = std::chrono::duration<double>(last_write - first_write).count();
    return report;
  }

 private:
  struct Rendered {
    std::vector<std::uint8_t> pixels;  // packed RGBA rows
    int width_px = 0;
    int height_px = 0;
    PixelFormat format = PixelFormat::kRgba32;
  };

  static ImageView view_of(const Rendered& frame) {
    return ImageView{frame.pixels.data(), frame.width_px, frame.height_px, frame.width_px * 4,
                     frame.format};
  }

  Clock::time_point due(std::int64_t tick) const { return origin_ + tick * period_ + period_ / 2; }

  const int fps_;
  const Clock::time_point origin_;
  const Clock::duration period_;
  LatestSlot<Rendered> rendered_;
  LatestSlot<std::vector<std::uint8_t>> spare_;  // buffers going back to publish()
};

}  // namespace toonface::daemon
