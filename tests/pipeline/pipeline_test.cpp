// The pipeline's threading and timing, with fake stages.
#include "daemon/pipeline.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <stdexcept>
#include <thread>

namespace toonface::daemon {
namespace {

constexpr int kWidth = 32;
constexpr int kHeight = 24;

// Delivers `count` frames at `fps` timestamps, as fast as it is asked.
class FakeSource : public io::FrameSource {
 public:
  FakeSource(int count, double fps, int fail_after = -1)
      : count_(count), fps_(fps), fail_after_(fail_after) {
    info_.width_px = kWidth;
    info_.height_px = kHeight;
    info_.fps = fps;
    info_.duration_s = count / fps;
    info_.description = "fake";
  }
  const io::SourceInfo& info() const override { return info_; }
  Result<std::optional<io::Frame>> read(io::FramePool& pool) override {
    if (fail_after_ >= 0 && next_ >= fail_after_) return Error{"fake: device gone"};
    if (next_ >= count_) return std::optional<io::Frame>{};
    auto lease = pool.acquire();
    if (!lease) {
      ++no_buffer_;
      return read(pool);
    }
    io::Frame frame;
    frame.pixels = std::move(*lease);
    std::memset(frame.pixels.data(), next_ & 0xff, frame.pixels.size_bytes());
    frame.width_px = kWidth;
    frame.height_px = kHeight;
    frame.stride_bytes = kWidth * 3;
    frame.capture_time_us = static_cast<std::int64_t>(next_ * 1e6 / fps_);
    frame.sequence = static_cast<std::uint64_t>(next_);
    ++next_;
    return std::optional<io::Frame>(std::move(frame));
  }
  std::uint64_t dropped_no_buffer() const override { return no_buffer_; }

 private:
  io::SourceInfo info_;
  int count_;
  double fps_;
  int fail_after_;
  int next_ = 0;
  std::uint64_t no_buffer_ = 0;
};

// Tracks every frame whose sequence is outside [lost_from, lost_to); yaw
// equals the sequence number so ticks can be matched to frames.
class FakeTracker : public tracker::FaceTracker {
 public:
  FakeTracker(int lost_from, int lost_to, int delay_ms = 0, bool check_pixels = true)
      : lost_from_(lost_from),
        lost_to_(lost_to),
        delay_ms_(delay_ms),
        check_pixels_(check_pixels) {}
  std::vector<tracker::Face> find_faces(const cv::Mat&, tracker::StillFraming) override {
    return {};
  }
  tracker::FaceState track(const cv::Mat& gray, std::int64_t t_us, std::uint64_t seq) override {
    if (delay_ms_ > 0) std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms_));
    // The frame reached the tracker intact (the pixels are the source's
    // frame number; a reopened source starts again, so only one source).
    if (check_pixels_) {
      EXPECT_EQ(gray.at<unsigned char>(0, 0), static_cast<unsigned char>(seq & 0xff));
    }
    tracker::FaceState s;
    s.capture_time_us = t_us;
    s.frame_sequence = seq;
    const int i = static_cast<int>(seq);
    s.tracked = i < lost_from_ || i >= lost_to_;
    s.face.pose.yaw_deg = static_cast<double>(seq % 30);
    return s;
  }
  tracker::TrackTiming last_timing() const override { return {}; }
  void recalibrate() override {}

 private:
  int lost_from_, lost_to_, delay_ms_;
  bool check_pixels_;
};

class FakeRenderer : public avatar::Renderer {
 public:
  // The ticks' rigs: which one (0 = the first, 1 after one replace_rig...)
  // each render drew, for the tests of a rig switch.
  explicit FakeRenderer(std::shared_ptr<std::vector<int>> rigs_drawn = nullptr)
      : rigs_drawn_(std::move(rigs_drawn)) {}
  ImageView render(const avatar::RigParams&) override {
    if (rigs_drawn_) rigs_drawn_->push_back(rig_);
    return ImageView{pixels_.data(), kWidth, kHeight, kWidth * 4, PixelFormat::kRgba32};
  }
  void replace_rig(avatar::Rig, int) override { ++rig_; }
  const std::string& gl_renderer() const override { return name_; }

 private:
  std::shared_ptr<std::vector<int>> rigs_drawn_;
  int rig_ = 0;
  std::vector<std::uint8_t> pixels_ = std::vector<std::uint8_t>(kWidth * kHeight * 4);
  std::string name_ = "fake";
};

// Throws where a real stage might (an allocation, a library's exception).
class ThrowingSource : public FakeSource {
 public:
  explicit ThrowingSource(int throw_at) : FakeSource(30, 15), throw_at_(throw_at) {}
  Result<std::optional<io::Frame>> read(io::FramePool& pool) override {
    if (read_++ == throw_at_) throw std::runtime_error("decoder ran out of memory");
    return FakeSource::read(pool);
  }

 private:
  int throw_at_, read_ = 0;
};
class ThrowingTracker : public FakeTracker {
 public:
  explicit ThrowingTracker(std::uint64_t throw_on) : FakeTracker(99, 99), throw_on_(throw_on) {}
  tracker::FaceState track(const cv::Mat& gray, std::int64_t t_us, std::uint64_t seq) override {
    if (seq == throw_on_) throw std::runtime_error("cv::Exception in the flow");
    return FakeTracker::track(gray, t_us, seq);
  }

 private:
  std::uint64_t throw_on_;
};
// Asks for a recalibration (as SIGUSR1 does) while tracking frame `ask_on`,
// and records the frames the recalibration reached it before.
class RecalibratedTracker : public FakeTracker {
 public:
  RecalibratedTracker(PipelineControl* control, std::uint64_t ask_on,
                      std::vector<std::uint64_t>* reached_before)
      : FakeTracker(99, 99), control_(control), ask_on_(ask_on), reached_(reached_before) {}
  tracker::FaceState track(const cv::Mat& gray, std::int64_t t_us, std::uint64_t seq) override {
    if (seq == ask_on_) control_->recalibrations.fetch_add(1);
    next_ = seq + 1;
    return FakeTracker::track(gray, t_us, seq);
  }
  void recalibrate() override { reached_->push_back(next_); }

 private:
  PipelineControl* control_;
  std::uint64_t ask_on_, next_ = 0;
  std::vector<std::uint64_t>* reached_;
};
class ThrowingRenderer : public FakeRenderer {
 public:
  explicit ThrowingRenderer(int throw_at) : throw_at_(throw_at) {}
  ImageView render(const avatar::RigParams& p) override {
    if (rendered_++ == throw_at_) throw std::runtime_error("renderer broke");
    return FakeRenderer::render(p);
  }

 private:
  int throw_at_, rendered_ = 0;
};

class RecordingSink : public io::FrameSink {
 public:
  explicit RecordingSink(std::vector<std::int64_t>* pts) : pts_(pts) {}
  Status write(const ImageView&, std::int64_t pts_us) override {
    pts_->push_back(pts_us);
    return {};
  }
  Status close() override { return {}; }
  const std::string& describe() const override { return name_; }

 private:
  std::vector<std::int64_t>* pts_;
  std::string name_ = "recording";
};

// Passes on every other frame, as a camera sink with no reader drops.
class HalfDroppingSink : public RecordingSink {
 public:
  using RecordingSink::RecordingSink;
  Status write(const ImageView& image, std::int64_t pts_us) override {
    if (++writes_ % 2 == 0) ++dropped_;
    return RecordingSink::write(image, pts_us);
  }
  std::uint64_t dropped_frames() const override { return dropped_; }

 private:
  std::uint64_t writes_ = 0, dropped_ = 0;
};

PipelineParts fake_parts(std::unique_ptr<io::FrameSource> source,
                         std::unique_ptr<tracker::FaceTracker> face_tracker,
                         std::vector<std::int64_t>* pts) {
  PipelineParts parts;
  parts.source = std::move(source);
  parts.tracker = std::move(face_tracker);
  parts.renderer = std::make_unique<FakeRenderer>();
  parts.sinks.push_back(std::make_unique<RecordingSink>(pts));
  return parts;
}

TEST(Pipeline, ReplayAsFastAsPossibleDoublesA15FpsSourceAt30Fps) {
  std::vector<std::int64_t> pts;
  std::vector<std::uint64_t> tick_frame;
  PipelineControl control;
  PipelineOptions options;
  options.pacing = Pacing::kAsFastAsPossible;
  const auto report = run_pipeline(
      fake_parts(std::make_unique<FakeSource>(30, 15), std::make_unique<FakeTracker>(99, 99), &pts),
      options, control, [&](std::uint64_t, const avatar::RigParams&, const tracker::FaceState& s) {
        tick_frame.push_back(s.frame_sequence);
      });
  EXPECT_EQ(report.frames_captured, 30u);
  EXPECT_EQ(report.frames_analysed, 30u);
  EXPECT_EQ(report.frames_dropped_slot, 0u);
  ASSERT_EQ(pts.size(), 60u);  // 2 s of source at 30 fps
  for (std::size_t k = 0; k < pts.size(); ++k) {
    EXPECT_NEAR(static_cast<double>(pts[k]), k * 1e6 / 30, 1.0);
    // Tick k (at k/30 s) shows the newest frame captured at or before it.
    EXPECT_EQ(tick_frame[k], k / 2) << "tick " << k;
  }
}

TEST(Pipeline, LostFaceEasesToNeutralAndBack) {
  std::vector<std::int64_t> pts;
  std::vector<double> presence_yaw;
  PipelineControl control;
  PipelineOptions options;
  options.pacing = Pacing::kAsFastAsPossible;
  options.mapper.follow_s = 0;
  options.mapper.lost_ease_s = 0.5;
  options.mapper.found_ease_s = 0.5;
  // Yaw is the frame number mod 30; lost for frames 60..89 (2 s).
  auto tracker = std::make_unique<FakeTracker>(60, 90);
  std::vector<avatar::RigParams> params;
  run_pipeline(fake_parts(std::make_unique<FakeSource>(150, 30), std::move(tracker), &pts), options,
               control, [&](std::uint64_t, const avatar::RigParams& p, const tracker::FaceState&) {
                 params.push_back(p);
               });
  ASSERT_EQ(params.size(), 150u);
  // 1 s after the loss (frame 90 is the first found again) the pose is neutral...
  EXPECT_NEAR(params[89].yaw_deg, 0.0, 1e-9);
  // ...right after the loss it is still mostly the tracked pose (yaw 29 at frame 59)...
  EXPECT_GT(params[61].yaw_deg, 20.0);
  // ...and the ease is monotone on the way down.
  for (int k = 61; k < 80; ++k) EXPECT_LE(params[k + 1].yaw_deg, params[k].yaw_deg + 1e-9);
  // Half an ease after the return, the avatar is back on the face.
  EXPECT_NEAR(params[110].yaw_deg, 110 % 30, 1e-6);
}

TEST(Pipeline, ReplayEndsWithTheSourceError) {
  std::vector<std::int64_t> pts;
  PipelineControl control;
  PipelineOptions options;
  options.pacing = Pacing::kAsFastAsPossible;
  const auto report = run_pipeline(fake_parts(std::make_unique<FakeSource>(30, 15, 10),
                                              std::make_unique<FakeTracker>(99, 99), &pts),
                                   options, control);
  ASSERT_TRUE(report.source_error.has_value());
  EXPECT_EQ(report.source_error->message, "fake: device gone");
  EXPECT_EQ(report.frames_captured, 10u);
}

TEST(Pipeline, AThrowingSourceEndsTheReplayWithAnErrorNamingIt) {
  std::vector<std::int64_t> pts;
  PipelineControl control;
  PipelineOptions options;
  options.pacing = Pacing::kAsFastAsPossible;
  const auto report = run_pipeline(
      fake_parts(std::make_unique<ThrowingSource>(10), std::make_unique<FakeTracker>(99, 99), &pts),
      options, control);
  ASSERT_TRUE(report.source_error.has_value());
  EXPECT_EQ(report.source_error->message, "fake: decoder ran out of memory");
  EXPECT_EQ(report.frames_captured, 10u);
}

TEST(Pipeline, AFrameTheTrackerThrowsOnIsNotTrackedAndTheNextOnesAre) {
  std::vector<std::int64_t> pts;
  std::vector<bool> tracked_by_frame(30);
  PipelineControl control;
  PipelineOptions options;
  options.pacing = Pacing::kAsFastAsPossible;
  const auto report = run_pipeline(
      fake_parts(std::make_unique<FakeSource>(30, 15), std::make_unique<ThrowingTracker>(7), &pts),
      options, control, [&](std::uint64_t, const avatar::RigParams&, const tracker::FaceState& s) {
        tracked_by_frame[s.frame_sequence] = s.tracked;
      });
  EXPECT_EQ(report.frames_analysed, 30u);
  EXPECT_EQ(report.frames_tracked, 29u);
  EXPECT_EQ(report.frames_track_failed, 1u);
  EXPECT_FALSE(tracked_by_frame[7]);
  EXPECT_TRUE(tracked_by_frame[6]);
  EXPECT_TRUE(tracked_by_frame[8]);
  EXPECT_EQ(pts.size(), 60u);  // the output went on to the source's end
}

// A recalibration request reaches the tracker once, before its next frame.
TEST(Pipeline, ARecalibrationRequestReachesTheTrackerOnceBeforeItsNextFrame) {
  std::vector<std::int64_t> pts;
  std::vector<std::uint64_t> reached_before;
  PipelineControl control;
  PipelineOptions options;
  options.pacing = Pacing::kAsFastAsPossible;
  run_pipeline(
      fake_parts(std::make_unique<FakeSource>(30, 15),
                 std::make_unique<RecalibratedTracker>(&control, 10, &reached_before), &pts),
      options, control);
  EXPECT_EQ(reached_before, std::vector<std::uint64_t>{11});
}

// The portrait's path into a running pipeline: the track thread's tap sees
// every analysed frame with its pixels, and a rig handed over through the
// control is drawn from the next tick on, in one replace_rig with the
// configured fade.
TEST(Pipeline, TheAnalysedTapSeesEveryFrameAndAHandedOverRigIsDrawnFromTheNextTick) {
  std::vector<std::int64_t> pts;
  PipelineControl control;
  PipelineOptions options;
  options.pacing = Pacing::kAsFastAsPossible;
  int tapped = 0;
  bool pixels_seen = true;
  options.analysed_tap = [&](const cv::Mat& bgr, const tracker::FaceState& state) {
    ++tapped;
    pixels_seen = pixels_seen && bgr.cols == kWidth && bgr.rows == kHeight && bgr.type() == CV_8UC3;
    // Handed over while frame 10 is analysed, as the portrait builder's
    // worker would (any thread).
    if (state.frame_sequence == 10) {
      std::lock_guard lock(control.mutex);
      control.pending_rig = avatar::Rig{};
    }
  };
  auto rigs_drawn = std::make_shared<std::vector<int>>();
  auto parts = fake_parts(std::make_unique<FakeSource>(30, 30),
                          std::make_unique<FakeTracker>(9999, 9999), &pts);
  parts.renderer = std::make_unique<FakeRenderer>(rigs_drawn);
  run_pipeline(std::move(parts), options, control);
  EXPECT_EQ(tapped, 30);
  EXPECT_TRUE(pixels_seen);
  ASSERT_EQ(rigs_drawn->size(), 30u);
  // The first rig until the hand-over, the second from then on, never back.
  // (The track thread runs up to a slot or two ahead of the render loop: the
  // hand-over at frame 10 reaches it at tick 8 at the earliest.)
  const auto first_new = std::find(rigs_drawn->begin(), rigs_drawn->end(), 1);
  ASSERT_NE(first_new, rigs_drawn->end());
  EXPECT_GE(first_new - rigs_drawn->begin(), 7);
  EXPECT_TRUE(std::all_of(first_new, rigs_drawn->end(), [](int r) { return r == 1; }));
  EXPECT_FALSE(control.pending_rig.has_value());
}

// The render loop runs on the caller's thread: its exception reaches the
// caller, after the capture and track threads have stopped (else joining
// them hangs: as fast as possible, both wait to hand over their next value).
TEST(Pipeline, ARendererThatThrowsStopsTheThreadsAndReachesTheCaller) {
  std::vector<std::int64_t> pts;
  PipelineControl control;
  PipelineOptions options;
  options.pacing = Pacing::kAsFastAsPossible;
  auto parts = fake_parts(std::make_unique<FakeSource>(1000, 30),
                          std::make_unique<FakeTracker>(9999, 9999), &pts);
  parts.renderer = std::make_unique<ThrowingRenderer>(5);
  EXPECT_THROW(run_pipeline(std::move(parts), options, control), std::runtime_error);
  EXPECT_TRUE(control.stop.load());
  EXPECT_EQ(pts.size(), 5u);
}

TEST(Pipeline, TheSinksDroppedFramesAreReported) {
  std::vector<std::int64_t> pts, pts2;
  PipelineControl control;
  PipelineOptions options;
  options.pacing = Pacing::kAsFastAsPossible;
  auto parts =
      fake_parts(std::make_unique<FakeSource>(30, 15), std::make_unique<FakeTracker>(99, 99), &pts);
  parts.sinks.push_back(std::make_unique<HalfDroppingSink>(&pts2));
  const auto report = run_pipeline(std::move(parts), options, control);
  EXPECT_EQ(pts2.size(), 60u);
  EXPECT_EQ(report.sink_dropped, 30u);
}

TEST(Pipeline, KeepAliveReopensALostSourceAndKeepsRendering) {
  std::vector<std::int64_t> pts;
  PipelineControl control;
  PipelineOptions options;
  options.pacing = Pacing::kRealtime;
  options.keep_alive = true;
  options.reopen_interval_ms = 20;
  auto parts = fake_parts(std::make_unique<FakeSource>(1000, 30, 5),
                          std::make_unique<FakeTracker>(99, 99, 0, false), &pts);
  std::atomic<int> reopens{0};
  parts.reopen = [&]() -> Result<std::unique_ptr<io::FrameSource>> {
    ++reopens;
    return std::unique_ptr<io::FrameSource>(std::make_unique<FakeSource>(1000, 30, 5));
  };
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    control.stop = true;
  });
  const auto report = run_pipeline(std::move(parts), options, control);
  stopper.join();
  EXPECT_GE(reopens.load(), 2);
  EXPECT_GE(report.source_losses, 2u);
  EXPECT_GT(report.frames_captured, 10u);
  EXPECT_GT(report.frames_rendered, 3u);  // the render loop never waited on capture
  EXPECT_FALSE(report.source_error.has_value());
}

TEST(Pipeline, ASlowTrackerDropsFramesInsteadOfStallingCapture) {
  std::vector<std::int64_t> pts;
  PipelineControl control;
  PipelineOptions options;
  options.pacing = Pacing::kRealtime;
  // 300 frames delivered as fast as the source can; the tracker needs 20 ms each.
  const auto report = run_pipeline(fake_parts(std::make_unique<FakeSource>(300, 1000),
                                              std::make_unique<FakeTracker>(999, 999, 20), &pts),
                                   options, control);
  EXPECT_EQ(report.frames_captured, 300u);
  EXPECT_LT(report.frames_analysed, report.frames_captured);
  EXPECT_GT(report.frames_dropped_slot + report.frames_dropped_no_buffer, 0u);
}

// A camera missing at a daemon's start: the pipeline starts without a
// source, renders the idle avatar to its sinks meanwhile, and takes frames
// once the opener succeeds.
TEST(Pipeline, WithoutASourceYetItRendersMeanwhileAndCapturesOnceItOpens) {
  std::vector<std::int64_t> pts;
  PipelineControl control;
  PipelineOptions options;
  options.pacing = Pacing::kRealtime;
  options.keep_alive = true;
  options.reopen_interval_ms = 20;
  auto parts = fake_parts(nullptr, std::make_unique<FakeTracker>(99, 99, 0, false), &pts);
  std::atomic<int> attempts{0};
  std::atomic<std::size_t> rendered{0}, rendered_before_open{0};
  parts.reopen = [&]() -> Result<std::unique_ptr<io::FrameSource>> {
    if (++attempts < 5) return Error{"/dev/video0: No such file or directory"};
    if (attempts == 5) rendered_before_open = rendered.load();
    return std::unique_ptr<io::FrameSource>(std::make_unique<FakeSource>(1000, 30));
  };
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    control.stop = true;
  });
  const auto report = run_pipeline_keeping_parts(
      parts, options, control,
      [&](std::uint64_t, const avatar::RigParams&, const tracker::FaceState&) { ++rendered; });
  stopper.join();
  EXPECT_GE(attempts.load(), 5);  // then again at each end of the fake's 1000 frames
  EXPECT_GT(rendered_before_open.load(), 0u) << "no idle avatar while the source was missing";
  EXPECT_GT(report.frames_captured, 0u);
  EXPECT_EQ(report.source_losses, 0u);  // never had it: not a loss
  ASSERT_NE(parts.source, nullptr) << "the source opened is the caller's afterwards";
  EXPECT_EQ(parts.source->info().description, "fake");
}

// A daemon's next run writes on to the sinks of the previous one: they stay
// open, in their order, and the pts go on from pts_origin_us.
TEST(Pipeline, KeepingThePartsLeavesTheSinksOpenForARunThatContinuesTheirClock) {
  std::vector<std::int64_t> pts, pts2;
  PipelineControl control;
  PipelineOptions options;
  options.pacing = Pacing::kAsFastAsPossible;
  auto parts =
      fake_parts(std::make_unique<FakeSource>(15, 15), std::make_unique<FakeTracker>(99, 99), &pts);
  parts.sinks.push_back(std::make_unique<HalfDroppingSink>(&pts2));
  const auto first = run_pipeline_keeping_parts(parts, options, control);
  ASSERT_EQ(parts.sinks.size(), 2u);
  EXPECT_EQ(parts.sinks[1]->describe(), "recording");
  EXPECT_EQ(first.sink_dropped, 15u);
  ASSERT_EQ(pts.size(), 30u);
  parts.source = std::make_unique<FakeSource>(15, 15);
  control.stop = false;  // a run ends with it set
  options.pts_origin_us = 2'000'000;
  const auto second = run_pipeline_keeping_parts(parts, options, control);
  ASSERT_EQ(pts.size(), 60u);
  EXPECT_EQ(pts[30], 2'000'000);
  EXPECT_NEAR(static_cast<double>(pts[59]), 2e6 + 29 * 1e6 / 30, 1.0);
  EXPECT_EQ(second.sink_dropped, 15u) << "the second run's drops only";
}
}  // namespace
}  // namespace toonface::daemon
