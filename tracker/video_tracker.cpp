#include "tracker/video_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "common/check.hpp"
#include "common/stopwatch.hpp"
#include "tracker/expression_measures.hpp"

namespace toonface::tracker {
namespace {

// verify() looks with the passes that see faces down to this share of the
// followed face's box (a face at an octave's edge is still seen), and no
// finer: a 185 px face at 720x480 is checked by the half-size pass alone, as
// before issue 14.
constexpr double kVerifyFaceShare = 0.9;
// verify(): a face this many times as wide as the followed one takes over.
// The person nearest the camera is the user: a small face in the
// background acquired while the user's was not seen (looking down, at the
// start of multi_face.avi) is given up at the next check.
constexpr double kCloserFaceWidthRatio = 1.5;
// A moved box further than this (share of the face's width, or relative
// size) from the box the landmarks give is taken to have drifted.
constexpr double kMaxBoxDrift = 0.3;
// How often the detector checks that a track is still on a face (verify()).
constexpr std::int64_t kVerifyIntervalUs = 1'000'000;
// verify(): a fit in the detector's box further than this from the track's
// (mean point distance / outer-eye-corner distance) re-anchors the track.
// Two fits of one face from different boxes differ by a few percent; the
// track stuck on a video14 still after a field-mixed frame (yaw -0.2, roll
// +11 where a fresh fit gives +10.4, -16.7) differs by far more.
constexpr double kReanchorDistance = 0.10;

}  // namespace

BoxFromShape BoxFromShape::calibrate(const cv::Rect& box, const cv::Rect2d& shape) {
  BoxFromShape m;
  m.centre_dx = ((box.x + box.width * 0.5) - (shape.x + shape.width * 0.5)) / shape.width;
  m.centre_dy = ((box.y + box.height * 0.5) - (shape.y + shape.height * 0.5)) / shape.height;
  m.width_scale = box.width / shape.width;
  m.height_scale = box.height / shape.height;
  return m;
}

cv::Rect BoxFromShape::apply(const cv::Rect2d& shape) const {
  const double w = shape.width * width_scale, h = shape.height * height_scale;
  const double cx = shape.x + shape.width * (0.5 + centre_dx);
  const double cy = shape.y + shape.height * (0.5 + centre_dy);
  return {static_cast<int>(std::lround(cx - w / 2)), static_cast<int>(std::lround(cy - h / 2)),
          static_cast<int>(std::lround(w)), static_cast<int>(std::lround(h))};
}

VideoTracker::VideoTracker(std::shared_ptr<const TrackerModels> models,
                           const TrackerSettings& settings)
    : models_(std::move(models)),
      settings_(settings),
      smoother_(settings.rigid_filter, settings.shape_filter),
      neutral_pose_(settings.neutral_pose_frames) {
  TOONFACE_CHECK(models_ != nullptr, "VideoTracker needs models");
  expression_ = models_->expression;
}

FaceState VideoTracker::track(const cv::Mat& gray, std::int64_t capture_time_us,
                              std::uint64_t frame_sequence) {
  TOONFACE_CHECK(gray.type() == CV_8UC1, "track needs an 8-bit grey image");
  timing_ = {};
  FaceState state;
  state.capture_time_us = capture_time_us;
  state.frame_sequence = frame_sequence;
  const double dt_s =
      last_time_us_ ? static_cast<double>(capture_time_us - *last_time_us_) / 1e6 : 0.0;
  last_time_us_ = capture_time_us;

  std::optional<Fit> fit;
  std::optional<FlowPyramid> current;  // this frame in the track's view
  if (track_) {
    if (!previous_pyramid_.levels.empty()) {
      const Stopwatch flow_time;
      current = flow_pyramid(gray, previous_pyramid_.view);
      timing_.flow_ms += flow_time.elapsed_ms();
    }
    Fit next = follow(gray, current ? *current : FlowPyramid{});
    if (next.checked.confidence >= settings_.min_confidence) {
      fit = std::move(next);
    } else {
      lose();
    }
  }
  if (fit) {
    Verdict verdict = verify(gray, capture_time_us, frame_sequence, *fit);
    if (verdict.elsewhere) {
      lose();
      fit = acquire_from(gray, *verdict.elsewhere);
    } else if (verdict.reanchored) {
      fit = std::move(verdict.reanchored);
    }
  }
  if (!fit) fit = acquire(gray, frame_sequence);
  if (!fit) {
    previous_pyramid_ = {};
    return state;
  }
  {
    const Stopwatch flow_time;
    previous_pyramid_ = next_pyramid(gray, std::move(current), fit->box_px);
    timing_.flow_ms += flow_time.elapsed_ms();
  }

  track_ = Track{fit->checked.raw, fit->box_px, fit->from_shape};
  const Landmarks smoothed = fit->checked.params
                                 ? smoother_.smooth(*models_->pdm, *fit->checked.params, dt_s)
                                 : fit->checked.raw;
  state.tracked = true;
  state.confidence = fit->checked.confidence;
  state.face.confidence = state.confidence;
  state.face.box_px = fit->box_px;
  state.face.landmarks = smoothed;
  const Stopwatch estimate_time;
  state.face.pose =
      neutral_pose_.apply(head_pose(*models_, settings_, gray.size(), state.face.landmarks));
  state.face.expression = expression_
                              ? expression_->estimate(gray, state.face.landmarks, state.face.pose)
                              : measure_expression(state.face.landmarks);
  timing_.estimate_ms += estimate_time.elapsed_ms();
  return state;
}

CheckedFit VideoTracker::fit_and_check(const cv::Mat& gray, const cv::Rect& box) {
  const Stopwatch timer;
  Landmarks raw = models_->fitter.fit(gray, box);
  timing_.landmarks_ms += timer.elapsed_ms();
  return check_fit(*models_, settings_.clamp_sigma, gray, std::move(raw));
}

// The followed face on this frame: fitted in the box moved from the last one.
VideoTracker::Fit VideoTracker::follow(const cv::Mat& gray, const FlowPyramid& pyramid) {
  const cv::Rect box = box_for_next_fit(pyramid);
  return Fit{fit_and_check(gray, box), box, track_->from_shape};
}

// The previous box moved with the face's flow (tracker/face_motion.hpp). The
// box from the landmark bounds, framed as the detector framed them at
// acquisition, is the fallback when the flow fails, and the anchor that keeps
// the moved box from drifting off the face over a long track.
cv::Rect VideoTracker::box_for_next_fit(const FlowPyramid& pyramid) {
  const cv::Rect shape_box = track_->from_shape.apply(landmark_bounds(track_->last_fit));
  if (pyramid.levels.empty() || previous_pyramid_.levels.empty() ||
      previous_pyramid_.view != pyramid.view || previous_pyramid_.size != pyramid.size)
    return shape_box;
  const Stopwatch timer;
  const std::optional<cv::Matx23d> m = face_motion(previous_pyramid_, pyramid, track_->last_fit);
  timing_.flow_ms += timer.elapsed_ms();
  if (!m) return shape_box;
  const cv::Rect moved = move_box(track_->box_px, *m);
  const double size_ratio = static_cast<double>(moved.width) / shape_box.width;
  const double offset =
      std::hypot((moved.x + moved.width / 2.0) - (shape_box.x + shape_box.width / 2.0),
                 (moved.y + moved.height / 2.0) - (shape_box.y + shape_box.height / 2.0)) /
      shape_box.width;
  if (std::abs(size_ratio - 1) > kMaxBoxDrift || offset > kMaxBoxDrift) return shape_box;
  return moved;
}

// The detector runs only in the worker: live on an earlier frame (so the
// frame loop never waits for it), its boxes framing this frame's fit. The search runs coarse to
// fine and stops at the first pass with a face, so a big face is found by a cheap pass and a small
// one still is found.
std::optional<VideoTracker::Fit> VideoTracker::acquire(const cv::Mat& gray,
                                                       std::uint64_t frame_sequence) {
  verification_.awaiting = false;  // an answer taken here serves the acquisition
  std::optional<AcquisitionWorker::Answer> answer = take_answer();
  std::optional<Fit> found;
  if (answer) found = acquire_from(gray, *answer);
  if (found) return found;
  submit(gray, passes_for(gray.size()), true, frame_sequence);
  // A replay waits for this frame's own answer: the face is found on the
  // frame the detector looked at, as per-frame detection finds it (a face
  // there from the first frame is tracked from the first frame), and the
  // result still does not depend on the machine's speed. Live, the answer
  // is picked up by a later frame.
  if (settings_.deterministic_acquisition) {
    answer = take_answer();
    if (answer) found = acquire_from(gray, *answer);
  }
  return found;
}

// The largest face that fits: identity is then kept by tracking.
std::optional<VideoTracker::Fit> VideoTracker::acquire_from(
    const cv::Mat& gray, const AcquisitionWorker::Answer& answer) {
  timing_.detect_ms = answer.detect_ms;
  for (const auto& [box, score] : answer.found_px) {
    if (score < 0) continue;
    CheckedFit c = fit_and_check(gray, box);
    if (c.confidence < settings_.min_confidence) continue;
    const BoxFromShape from_shape = BoxFromShape::calibrate(box, landmark_bounds(c.raw));
    smoother_.reset();
    verification_.last_us = std::nullopt;
    return Fit{std::move(c), box, from_shape};
  }
  return std::nullopt;
}

// While tracking, once a second, the worker looks at a frame again (off the
// frame loop, like acquisition). A fit in a box that is not on the face any
// more (after a cut, or a head move too fast for the flow) still looks like
// a face to the shape model, and the box never moves back: on three held
// stills of video14 the track stayed where the first one had the face, 110 px
// off the second one, at confidence 1. So:
// - faces found, but nothing at all where the track is (not even a weak
//   candidate): the track is dropped and the largest face acquired;
// - a face found where the track is: it is fitted in the detector's box
//   (moved as the track moved since the frame the worker saw) and, when that
//   fit and the track's disagree by more than kReanchorDistance, it replaces
//   the track's: a fit can also stick in the wrong shape on the right face
//   (after a frame that mixes two images, as an interlaced camera gives at a
//   cut), and the box from it then never frees it;
// - a face the detector cannot see (turned away) is kept.
VideoTracker::Verdict VideoTracker::verify(const cv::Mat& gray, std::int64_t capture_time_us,
                                           std::uint64_t frame_sequence, const Fit& tracked) {
  if (verification_.awaiting) {
    std::optional<AcquisitionWorker::Answer> answer = take_answer();
    if (!answer) return {};  // live: not ready yet
    verification_.awaiting = false;
    const auto is_face = [](const FaceDetector::Scored& f) { return f.score >= 0; };
    if (std::none_of(answer->found_px.begin(), answer->found_px.end(), is_face)) return {};
    // Judged against the box the track had on the frame the worker saw.
    const cv::Rect then = verification_.box_then_px;
    const auto on_track = [&](const FaceDetector::Scored& f) {
      const cv::Rect& d = f.box;
      const cv::Point dc(d.x + d.width / 2, d.y + d.height / 2);
      const cv::Point tc(then.x + then.width / 2, then.y + then.height / 2);
      return then.contains(dc) || d.contains(tc);
    };
    const auto closer = [&](const FaceDetector::Scored& f) {
      return is_face(f) && !on_track(f) && f.box.width >= kCloserFaceWidthRatio * then.width;
    };
    if (std::any_of(answer->found_px.begin(), answer->found_px.end(), closer))
      return {std::move(answer), {}};
    const auto here = std::find_if(answer->found_px.begin(), answer->found_px.end(),
                                   [&](const auto& f) { return is_face(f) && on_track(f); });
    if (here != answer->found_px.end()) return {{}, reanchor(gray, here->box, then, tracked)};
    if (std::any_of(answer->found_px.begin(), answer->found_px.end(), on_track)) return {};
    return {std::move(answer), {}};
  }
  if (!verification_.last_us) verification_.last_us = capture_time_us;
  if (capture_time_us - *verification_.last_us < kVerifyIntervalUs || worker_.pending()) return {};
  verification_.last_us = capture_time_us;
  // Every pass that can see the followed face, so the check finds it, and
  // faces as big elsewhere; not the finer ones (a small face in the
  // background is no reason to look twice).
  const std::span<const ScanPass> passes =
      passes_seeing(passes_for(gray.size()), kVerifyFaceShare * tracked.box_px.width);
  submit(gray, {passes.begin(), passes.end()}, false, frame_sequence);
  verification_.awaiting = true;
  verification_.box_then_px = tracked.box_px;
  return {};
}

// The fit in `detected` (a detector box on the frame whose track box was
// `then`), moved and scaled as the track's box has since, if it is confident
// and far from `tracked`; then the track continues from it.
std::optional<VideoTracker::Fit> VideoTracker::reanchor(const cv::Mat& gray,
                                                        const cv::Rect& detected,
                                                        const cv::Rect& then, const Fit& tracked) {
  // The track's motion since `then`: a zoom about its centre, then a shift.
  const cv::Rect& now = tracked.box_px;
  const double zoom = then.width > 0 ? static_cast<double>(now.width) / then.width : 1.0;
  const cv::Point2d from(then.x + then.width / 2.0, then.y + then.height / 2.0);
  const cv::Point2d to(now.x + now.width / 2.0, now.y + now.height / 2.0);
  const cv::Matx23d motion(zoom, 0, to.x - zoom * from.x, 0, zoom, to.y - zoom * from.y);
  const cv::Rect box = move_box(detected, motion);
  CheckedFit c = fit_and_check(gray, box);
  if (c.confidence < settings_.min_confidence) return std::nullopt;
  const auto& a = tracked.checked.raw.points_px;
  const auto& b = c.raw.points_px;
  const double eyes = cv::norm(a[36] - a[45]);
  if (eyes <= 0) return std::nullopt;
  double sum = 0;
  for (int i = 0; i < kLandmarkCount; ++i)
    sum += cv::norm(a[static_cast<size_t>(i)] - b[static_cast<size_t>(i)]);
  if (sum / kLandmarkCount / eyes <= kReanchorDistance) return std::nullopt;
  const BoxFromShape from_shape = BoxFromShape::calibrate(box, landmark_bounds(c.raw));
  smoother_.reset();
  return Fit{std::move(c), box, from_shape};
}

std::optional<AcquisitionWorker::Answer> VideoTracker::take_answer() {
  if (!settings_.deterministic_acquisition) return worker_.poll();
  const Stopwatch timer;
  auto answer = worker_.wait();
  timing_.wait_ms += timer.elapsed_ms();
  return answer;
}

const std::vector<ScanPass>& VideoTracker::passes_for(cv::Size frame) {
  if (frame != passes_size_) {
    passes_ = search_passes(frame, settings_.min_face_px);
    passes_size_ = frame;
  }
  return passes_;
}

void VideoTracker::submit(const cv::Mat& gray, std::vector<ScanPass> passes,
                          bool stop_at_first_face, std::uint64_t frame_sequence) {
  if (worker_.pending()) return;
  // The worker keeps its own copy: the caller's frame goes back to its pool.
  worker_.submit(gray.clone(), std::move(passes), stop_at_first_face, frame_sequence);
}

FlowPyramid VideoTracker::next_pyramid(const cv::Mat& gray, std::optional<FlowPyramid> current,
                                       const cv::Rect& box_px) {
  if (current && view_keeps(current->view, box_px, gray.size())) return std::move(*current);
  return flow_pyramid(gray, flow_view(box_px, gray.size()));
}

void VideoTracker::recalibrate() {
  if (expression_) expression_->reset_user();
  neutral_pose_ = NeutralPose(settings_.neutral_pose_frames);
}

void VideoTracker::lose() {
  // The next face may be someone else: calibrate the neutral face afresh.
  if (expression_) expression_->reset_user();
  track_.reset();
  smoother_.reset();
}

}  // namespace toonface::tracker
