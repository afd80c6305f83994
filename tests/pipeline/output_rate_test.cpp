// The live output's fixed rate (daemon/pipeline_output.hpp): the sinks get
// one frame per output tick at the configured rate whatever the renderer
// manages, the newest rendered frame or the previous one again.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <thread>
#include <vector>

#include "daemon/pipeline.hpp"
#include "daemon/pipeline_output.hpp"

namespace toonface::daemon {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr int kWidth = 16;
constexpr int kHeight = 8;

struct Write {
  std::int64_t pts_us;
  std::uint8_t first_byte;  // which rendered frame it showed
  bool repeat;
};

// What a FakeSink got; outlives the sink (the pipeline destroys its sinks).
class SinkLog {
 public:
  std::vector<Write> writes() const {
    std::lock_guard lock(mutex_);
    return writes_;
  }
  // Returns the call's index.
  int add(const Write& write, bool failed) {
    std::lock_guard lock(mutex_);
    if (!failed) writes_.push_back(write);
    return calls_++;
  }
  int calls() const {
    std::lock_guard lock(mutex_);
    return calls_;
  }
  // Every call in order: 'P'repare, 'W'rite or 'R'epeat, and the frame.
  void add_event(char kind, std::uint8_t frame) {
    std::lock_guard lock(mutex_);
    events_.emplace_back(kind, frame);
  }
  std::vector<std::pair<char, std::uint8_t>> events() const {
    std::lock_guard lock(mutex_);
    return events_;
  }

 private:
  mutable std::mutex mutex_;
  int calls_ = 0;
  std::vector<Write> writes_;
  std::vector<std::pair<char, std::uint8_t>> events_;
};

// Records every call; fails the calls whose index is in [fail_from, fail_to).
class FakeSink : public io::FrameSink {
 public:
  explicit FakeSink(int fail_from = -1, int fail_to = -1, bool fixed_rate = true)
      : fail_from_(fail_from), fail_to_(fail_to), fixed_rate_(fixed_rate) {}
  Status write(const ImageView& frame, std::int64_t pts_us) override {
    return record(frame, pts_us, false);
  }
  Status repeat(const ImageView& frame, std::int64_t pts_us) override {
    return record(frame, pts_us, true);
  }
  void prepare(const ImageView& frame) override { log_->add_event('P', frame.data[0]); }
  Status close() override { return {}; }
  const std::string& describe() const override { return name_; }
  bool wants_fixed_rate() const override { return fixed_rate_; }  // true: a v4l2loopback camera

  std::shared_ptr<const SinkLog> log() const { return log_; }

 private:
  Status record(const ImageView& frame, std::int64_t pts_us, bool repeat) {
    log_->add_event(repeat ? 'R' : 'W', frame.data[0]);
    const int index = log_->calls();
    const bool failed = index >= fail_from_ && index < fail_to_;
    log_->add({pts_us, frame.data[0], repeat}, failed);
    if (failed) return Error{"fake sink: write failed"};
    return {};
  }

  int fail_from_, fail_to_;
  bool fixed_rate_;
  std::shared_ptr<SinkLog> log_ = std::make_shared<SinkLog>();
  std::string name_ = "fake";
};

// A renderer's frames: every byte is the frame's number.
ImageView frame_of(std::vector<std::uint8_t>& pixels, int number) {
  pixels.assign(static_cast<std::size_t>(kWidth) * kHeight * 4, static_cast<std::uint8_t>(number));
  return ImageView{pixels.data(), kWidth, kHeight, kWidth * 4, PixelFormat::kRgba32};
}

// Publishes `frames` frames, one per `interval` (a renderer that slow), on
// the calling thread while another thread runs the writer.
OutputReport run_writer(std::vector<std::unique_ptr<io::FrameSink>>& sinks, int fps, int frames,
                        std::chrono::milliseconds interval) {
  OutputWriter writer(fps, Clock::now());
  SinkSet set(sinks);
  OutputReport report;
  std::thread output([&] { report = writer.run(set); });
  std::vector<std::uint8_t> pixels;
  const auto start = Clock::now();
  for (int i = 0; i < frames; ++i) {
    std::this_thread::sleep_until(start + i * interval);
    writer.publish(frame_of(pixels, i + 1));
  }
  std::this_thread::sleep_until(start + frames * interval);
  writer.close();
  output.join();
  return report;
}

// The writes keep one 1/fps clock: each pts one period after the one before,
// none twice, except where the report says the output thread itself woke
// too late and skipped ticks (a loaded machine's scheduler, at most a
// couple of times in a run; never a burst to catch up).
void expect_unbroken_clock(const std::vector<Write>& writes, int fps, const OutputReport& report) {
  const double period_us = 1e6 / fps;
  std::uint64_t skipped = 0;
  for (std::size_t i = 1; i < writes.size(); ++i) {
    const double gap = static_cast<double>(writes[i].pts_us - writes[i - 1].pts_us) / period_us;
    ASSERT_NEAR(gap, std::round(gap), 1.0 / period_us) << "write " << i << ": off the clock";
    ASSERT_GE(std::round(gap), 1.0) << "write " << i << ": a tick written twice";
    skipped += static_cast<std::uint64_t>(std::round(gap)) - 1;
  }
  EXPECT_EQ(skipped, report.missed) << "ticks skipped that the report does not count";
  EXPECT_LE(report.missed, 2u)
      << "the output thread fell behind more than a loaded machine explains";
}

TEST(OutputRate, ASlowRendererIsRepeatedAtTheOutputRate) {
  // A 5 fps renderer for 2 s into a 30 fps output.
  std::vector<std::unique_ptr<io::FrameSink>> sinks;
  sinks.push_back(std::make_unique<FakeSink>());
  const auto sink = static_cast<FakeSink*>(sinks[0].get())->log();
  const OutputReport report = run_writer(sinks, 30, 10, 200ms);
  const auto writes = sink->writes();

  ASSERT_EQ(writes.size(), report.written);
  // From the first frame (t = 0) to close (t = 2 s): ~60 writes.
  EXPECT_GE(report.written, 54u);
  EXPECT_LE(report.written, 62u);
  EXPECT_NEAR(report.rate_fps(), 30.0, 1.5);
  EXPECT_GE(report.full_seconds, 1u);  // 2 when the last write falls just past 2 s
  EXPECT_LE(report.full_seconds, 2u);
  EXPECT_GE(report.slowest_second, 28u);
  expect_unbroken_clock(writes, 30, report);
  // Each of the 10 frames written once fresh, then repeated until the next.
  std::uint64_t fresh = 0;
  for (std::size_t i = 0; i < writes.size(); ++i) {
    if (!writes[i].repeat) {
      ++fresh;
      if (i > 0) {
        EXPECT_EQ(writes[i].first_byte, writes[i - 1].first_byte + 1) << "write " << i;
      }
    } else {
      ASSERT_GT(i, 0u);
      EXPECT_EQ(writes[i].first_byte, writes[i - 1].first_byte) << "write " << i;
    }
  }
  EXPECT_EQ(fresh, 10u);
  EXPECT_EQ(report.repeated, report.written - fresh);
  EXPECT_FALSE(writes.front().repeat);
  EXPECT_EQ(writes.front().first_byte, 1);
  // Each fresh frame was handed to prepare() (the conversion, off the
  // tick) before the write of it, and only then.
  const auto events = sink->events();
  for (std::size_t i = 0; i < events.size(); ++i) {
    if (events[i].first == 'W') {
      ASSERT_GT(i, 0u);
      EXPECT_EQ(events[i - 1].first, 'P') << "event " << i;
      EXPECT_EQ(events[i - 1].second, events[i].second) << "event " << i;
    }
    if (events[i].first == 'P' && i + 1 < events.size()) {
      EXPECT_EQ(events[i + 1].first, 'W') << "event " << i;
    }
  }
}

TEST(OutputRate, ARendererThatKeepsUpIsNeverRepeated) {
  // 30 fps in, 30 fps out, for 1 s: each frame once (a loaded machine may
  // delay a frame past its tick now and then, hence the small allowance).
  std::vector<std::unique_ptr<io::FrameSink>> sinks;
  sinks.push_back(std::make_unique<FakeSink>());
  const OutputReport report = run_writer(sinks, 30, 30, std::chrono::milliseconds(1000 / 30));
  EXPECT_GE(report.written, 28u);
  EXPECT_LE(report.repeated, 3u);
  expect_unbroken_clock(static_cast<FakeSink*>(sinks[0].get())->log()->writes(), 30, report);
}

TEST(OutputRate, AFailingSinkNeitherStopsNorSlowsTheOthers) {
  std::vector<std::unique_ptr<io::FrameSink>> sinks;
  sinks.push_back(std::make_unique<FakeSink>(5, 15));  // fails 10 writes, then recovers
  sinks.push_back(std::make_unique<FakeSink>());
  const auto failing = static_cast<FakeSink*>(sinks[0].get())->log();
  const auto healthy = static_cast<FakeSink*>(sinks[1].get())->log();
  const OutputReport report = run_writer(sinks, 30, 4, 250ms);
  EXPECT_EQ(report.sink_errors, 10u);
  EXPECT_EQ(healthy->writes().size(), report.written);
  EXPECT_EQ(failing->writes().size(), report.written - 10);
  EXPECT_GE(report.written, 27u);
  expect_unbroken_clock(healthy->writes(), 30, report);
}

TEST(OutputRate, NothingIsWrittenBeforeTheFirstFrame) {
  std::vector<std::unique_ptr<io::FrameSink>> sinks;
  sinks.push_back(std::make_unique<FakeSink>());
  OutputWriter writer(30, Clock::now());
  SinkSet set(sinks);
  OutputReport report;
  std::thread output([&] { report = writer.run(set); });
  std::this_thread::sleep_for(100ms);
  writer.close();
  output.join();
  EXPECT_EQ(report.written, 0u);
  EXPECT_TRUE(static_cast<FakeSink*>(sinks[0].get())->log()->writes().empty());
}

// The whole live pipeline with a renderer 10x slower than the output.
class EndlessSource : public io::FrameSource {
 public:
  EndlessSource() {
    info_.width_px = kWidth;
    info_.height_px = kHeight;
    info_.fps = 30;
    info_.description = "endless";
  }
  const io::SourceInfo& info() const override { return info_; }
  Result<std::optional<io::Frame>> read(io::FramePool& pool) override {
    std::this_thread::sleep_for(33ms);
    auto lease = pool.acquire();
    if (!lease) return read(pool);  // the tracker still holds them all: wait a frame
    io::Frame frame;
    frame.pixels = std::move(*lease);
    frame.width_px = kWidth;
    frame.height_px = kHeight;
    frame.stride_bytes = kWidth * 3;
    frame.capture_time_us = next_ * 33'333;
    frame.sequence = static_cast<std::uint64_t>(next_++);
    return std::optional<io::Frame>(std::move(frame));
  }
  std::uint64_t dropped_no_buffer() const override { return 0; }

 private:
  io::SourceInfo info_;
  std::int64_t next_ = 0;
};

class NoFaceTracker : public tracker::FaceTracker {
 public:
  std::vector<tracker::Face> find_faces(const cv::Mat&, tracker::StillFraming) override {
    return {};
  }
  tracker::FaceState track(const cv::Mat&, std::int64_t t_us, std::uint64_t seq) override {
    tracker::FaceState state;
    state.capture_time_us = t_us;
    state.frame_sequence = seq;
    return state;
  }
  tracker::TrackTiming last_timing() const override { return {}; }
  void recalibrate() override {}
};

class SlowRenderer : public avatar::Renderer {
 public:
  ImageView render(const avatar::RigParams&) override {
    std::this_thread::sleep_for(300ms);
    ++frames_;
    return frame_of(pixels_, frames_);
  }
  void replace_rig(avatar::Rig, int) override {}
  const std::string& gl_renderer() const override { return name_; }

 private:
  std::vector<std::uint8_t> pixels_;
  int frames_ = 0;
  std::string name_ = "slow";
};

TEST(OutputRate, TheLivePipelineWritesAtItsRateWithASlowRenderer) {
  PipelineParts parts;
  parts.source = std::make_unique<EndlessSource>();
  parts.tracker = std::make_unique<NoFaceTracker>();
  parts.renderer = std::make_unique<SlowRenderer>();
  parts.sinks.push_back(std::make_unique<FakeSink>(20, 25));
  const auto sink = static_cast<FakeSink*>(parts.sinks[0].get())->log();
  PipelineControl control;
  PipelineOptions options;
  options.pacing = Pacing::kRealtime;
  options.output_fps = 30;
  options.keep_alive = true;
  std::thread stopper([&] {
    std::this_thread::sleep_for(2500ms);
    control.stop = true;
  });
  const PipelineReport report = run_pipeline(std::move(parts), options, control);
  stopper.join();
  // ~3 frames a second rendered, 30 written: the rest are repeats.
  EXPECT_GE(report.frames_rendered, 5u);
  EXPECT_LE(report.frames_rendered, 10u);
  EXPECT_GT(report.late_ticks, 40u);
  EXPECT_GE(report.frames_written, 55u);
  EXPECT_EQ(report.frames_repeated + report.frames_rendered, report.frames_written);
  EXPECT_NEAR(report.output_rate_fps, 30.0, 1.5);
  EXPECT_GE(report.output_slowest_second, 28u);
  EXPECT_EQ(report.sink_errors, 5u);
  EXPECT_EQ(sink->writes().size(), report.frames_written - 5);
}

TEST(OutputRate, SinksWithTimestampsStayOnTheRenderLoop) {
  // A file or RTP sink beside the camera: written once per rendered frame,
  // never repeated (its pts carry the gaps).
  PipelineParts parts;
  parts.source = std::make_unique<EndlessSource>();
  parts.tracker = std::make_unique<NoFaceTracker>();
  parts.renderer = std::make_unique<SlowRenderer>();
  parts.sinks.push_back(std::make_unique<FakeSink>(-1, -1, /*fixed_rate=*/false));
  parts.sinks.push_back(std::make_unique<FakeSink>());
  const auto file = static_cast<FakeSink*>(parts.sinks[0].get())->log();
  const auto camera = static_cast<FakeSink*>(parts.sinks[1].get())->log();
  PipelineControl control;
  PipelineOptions options;
  options.keep_alive = true;
  std::thread stopper([&] {
    std::this_thread::sleep_for(1500ms);
    control.stop = true;
  });
  const PipelineReport report = run_pipeline(std::move(parts), options, control);
  stopper.join();
  const auto file_writes = file->writes();
  EXPECT_EQ(file_writes.size(), report.frames_rendered);
  for (const Write& w : file_writes) EXPECT_FALSE(w.repeat);
  // Skipped render ticks show as pts gaps of whole periods.
  for (std::size_t i = 1; i < file_writes.size(); ++i)
    EXPECT_GT(file_writes[i].pts_us - file_writes[i - 1].pts_us, 2 * 33'333);
  EXPECT_EQ(camera->writes().size(), report.frames_written);
  EXPECT_GT(report.frames_written, 3 * report.frames_rendered);
}

}  // namespace
}  // namespace toonface::daemon
