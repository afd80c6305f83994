// Ties detector, landmark fitter, shape model, smoothing, pose and
// expression together.
#include "tracker/face_tracker.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "common/check.hpp"
#include "tracker/acquisition_worker.hpp"
#include "tracker/detector.hpp"
#include "tracker/expression_estimator.hpp"
#include "tracker/expression_measures.hpp"
#include "tracker/face_motion.hpp"
#include "tracker/geometric_pose.hpp"
#include "tracker/landmark_fitter.hpp"
#include "tracker/pnp_pose.hpp"
#include "tracker/pose_model.hpp"
#include "tracker/shape_model.hpp"
#include "tracker/still_detector.hpp"

namespace toonface::tracker {
namespace {

// Where dlib's detector puts its box inside a tight face crop, as fractions
// of the crop (assume_face): the medians over 356 GENKI-4K crops (OpenCV
// Haar boxes, every 10th file, enlarged to 256 px) where dlib found the face.
// The shape predictor only works well on boxes framed like its training boxes.
constexpr double kCropBoxLeft = 0.070;
constexpr double kCropBoxTop = 0.164;
constexpr double kCropBoxWidth = 0.844;
constexpr double kCropBoxHeight = 0.844;

// Image contrast (grey-level standard deviation inside the face's bounds)
// below which no face can be there (a black or covered frame), and above
// which contrast raises no doubt. A dim webcam face measures 20-40.
constexpr double kContrastNone = 4.0;
constexpr double kContrastFull = 10.0;

constexpr double kMinDetectWidthPx = 320.0;

// The point that takes point i's place in the mirror image (iBUG 68-point
// markup: jaw 0-16, brows 17-26, nose 27-35, eyes 36-47, mouth 48-67).
constexpr std::array<int, kLandmarkCount> kMirroredPoint = {
    16, 15, 14, 13, 12, 11, 10, 9,  8,  7,  6,  5,  4,  3,  2,  1,  0,  26, 25, 24, 23, 22, 21,
    20, 19, 18, 17, 27, 28, 29, 30, 35, 34, 33, 32, 31, 45, 44, 43, 42, 47, 46, 39, 38, 37, 36,
    41, 40, 54, 53, 52, 51, 50, 49, 48, 59, 58, 57, 56, 55, 64, 63, 62, 61, 60, 67, 66, 65};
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

cv::Rect2d landmark_bounds(const Landmarks& landmarks) {
  float x0 = landmarks.points_px[0].x, x1 = x0, y0 = landmarks.points_px[0].y, y1 = y0;
  for (const auto& p : landmarks.points_px) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  return {x0, y0, x1 - x0, y1 - y0};
}

// How a detector box sits relative to the landmarks fitted in it; used to
// turn the previous frame's landmarks back into a detector-like box.
struct BoxFromShape {
  double centre_dx = 0, centre_dy = 0;  // in units of the landmark bounds' size
  double width_scale = 1, height_scale = 1;

  static BoxFromShape calibrate(const cv::Rect& box, const cv::Rect2d& shape) {
    BoxFromShape m;
    m.centre_dx = ((box.x + box.width * 0.5) - (shape.x + shape.width * 0.5)) / shape.width;
    m.centre_dy = ((box.y + box.height * 0.5) - (shape.y + shape.height * 0.5)) / shape.height;
    m.width_scale = box.width / shape.width;
    m.height_scale = box.height / shape.height;
    return m;
  }
  cv::Rect apply(const cv::Rect2d& shape) const {
    const double w = shape.width * width_scale, h = shape.height * height_scale;
    const double cx = shape.x + shape.width * (0.5 + centre_dx);
    const double cy = shape.y + shape.height * (0.5 + centre_dy);
    return {static_cast<int>(std::lround(cx - w / 2)), static_cast<int>(std::lround(cy - h / 2)),
            static_cast<int>(std::lround(w)), static_cast<int>(std::lround(h))};
  }
};

// 1 up to `good`, falling linearly to 0 at `bad`.
double ramp_down(double value, double good, double bad) {
  if (value <= good) return 1;
  if (value >= bad) return 0;
  return (bad - value) / (bad - good);
}

double contrast_inside(const cv::Mat& gray, const cv::Rect2d& bounds) {
  const cv::Rect r = cv::Rect(bounds) & cv::Rect(0, 0, gray.cols, gray.rows);
  if (r.area() < 16) return 0;
  cv::Scalar mean, sd;
  cv::meanStdDev(gray(r), mean, sd);
  return sd[0];
}

double inside_share(const Landmarks& landmarks, const cv::Size& image) {
  int inside = 0;
  for (const auto& p : landmarks.points_px)
    if (p.x >= 0 && p.y >= 0 && p.x < image.width && p.y < image.height) ++inside;
  return static_cast<double>(inside) / kLandmarkCount;
}

// The fit with its quality figures.
struct Checked {
  Landmarks raw;
  std::optional<ShapeParams> params;  // with a shape model
  double confidence = 0;
};

class DlibFaceTracker final : public FaceTracker {
 public:
  DlibFaceTracker(LandmarkFitter fitter, PoseMapping mapping,
                  std::optional<PointDistributionModel> pdm, std::optional<FaceModel3d> face3d,
                  StillDetector still_detector, std::optional<ExpressionEstimator> estimator,
                  const TrackerSettings& settings)
      : fitter_(std::move(fitter)),
        mapping_(mapping),
        pdm_(std::move(pdm)),
        face3d_(std::move(face3d)),
        still_detector_(std::move(still_detector)),
        estimator_(std::move(estimator)),
        settings_(settings) {}

  std::vector<Face> find_faces(const cv::Mat& gray, bool assume_face) override {
    TOONFACE_CHECK(gray.type() == CV_8UC1, "find_faces needs an 8-bit grey image");
    timing_ = {};
    std::vector<Face> faces;
    if (assume_face) {
      const cv::Rect box(static_cast<int>(std::lround(kCropBoxLeft * gray.cols)),
                         static_cast<int>(std::lround(kCropBoxTop * gray.rows)),
                         static_cast<int>(std::lround(kCropBoxWidth * gray.cols)),
                         static_cast<int>(std::lround(kCropBoxHeight * gray.rows)));
      const Checked c = check(gray, fitter_.fit(gray, box));
      faces.push_back(make_face(gray, box, shape_of(c)));
      faces.back().expression = still_expression(gray, faces.back());
      return faces;
    }
    // Later stages only when the earlier ones found nobody: they cost more
    // and bring more false positives for the shape model to reject.
    for (int stage = 0; stage < kStillStageCount && faces.empty(); ++stage) {
      for (const StillCandidate& candidate : still_detector_.detect(gray, stage)) {
        Landmarks raw = fit_candidate(gray, candidate);
        const Checked c = check(gray, raw);
        if (c.confidence < settings_.min_confidence) continue;
        Face face = make_face(gray, candidate.box_px, shape_of(c));
        // One face per person: candidates from several detectors overlap.
        const cv::Rect2d b = landmark_bounds(face.landmarks);
        const bool duplicate = std::any_of(faces.begin(), faces.end(), [&](const Face& f) {
          const cv::Rect2d o = landmark_bounds(f.landmarks);
          return (b & o).area() > 0.5 * std::min(b.area(), o.area());
        });
        if (duplicate) continue;
        face.expression = still_expression(gray, face);
        faces.push_back(face);
      }
    }
    std::stable_sort(faces.begin(), faces.end(), [](const Face& a, const Face& b) {
      return landmark_bounds(a.landmarks).area() > landmark_bounds(b.landmarks).area();
    });
    return faces;
  }

  FaceState track(const cv::Mat& gray, std::int64_t capture_time_us,
                  std::uint64_t frame_sequence) override {
    TOONFACE_CHECK(gray.type() == CV_8UC1, "track needs an 8-bit grey image");
    timing_ = {};
    FaceState state;
    state.capture_time_us = capture_time_us;
    state.frame_sequence = frame_sequence;
    const double dt_s =
        last_time_us_ ? static_cast<double>(capture_time_us - *last_time_us_) / 1e6 : 0.0;
    last_time_us_ = capture_time_us;

    // Half size is plenty for the flow, and the detector works at that
    // scale anyway (detect_scale).
    const double small_scale = small_frame_scale(gray);
    cv::Mat small;
    if (small_scale < 1.0) {
      cv::resize(gray, small, cv::Size(), small_scale, small_scale, cv::INTER_AREA);
    } else {
      small = gray.clone();
    }
    const auto flow_start = Clock::now();
    FlowPyramid pyramid = flow_pyramid(small);
    timing_.flow_ms += ms_since(flow_start);
    std::optional<Checked> fit;
    if (previous_) {
      const cv::Rect box = box_for_next_fit(pyramid, small_scale);
      Checked c = check(gray, timed_fit(gray, box));
      if (c.confidence >= settings_.min_confidence) {
        fit = std::move(c);
        box_ = box;
      } else {
        lose();
      }
    }
    previous_pyramid_ = std::move(pyramid);
    if (fit) {
      Verdict verdict = verify(gray, small, small_scale, capture_time_us, frame_sequence, *fit);
      if (verdict.elsewhere) {
        lose();
        fit = acquire_from(gray, *verdict.elsewhere);
      } else if (verdict.reanchored) {
        fit = std::move(verdict.reanchored);
      }
    }
    if (!fit) fit = acquire(gray, small, small_scale, frame_sequence);
    if (!fit) return state;

    previous_ = fit->raw;
    const Landmarks smoothed = smooth(*fit, dt_s);
    state.tracked = true;
    state.confidence = fit->confidence;
    state.face = make_face(gray, box_, smoothed);
    state.face.pose = neutralise(state.face.pose);
    const auto estimate_start = Clock::now();
    state.face.expression = estimator_
                                ? estimator_->estimate(gray, state.face.landmarks, state.face.pose)
                                : measure_expression(state.face.landmarks);
    timing_.estimate_ms += ms_since(estimate_start);
    return state;
  }

  TrackTiming last_timing() const override { return timing_; }

 private:
  using Clock = std::chrono::steady_clock;
  static double ms_since(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  }

  Landmarks timed_fit(const cv::Mat& gray, const cv::Rect& box) {
    const auto start = Clock::now();
    Landmarks l = fitter_.fit(gray, box);
    timing_.landmarks_ms += ms_since(start);
    return l;
  }

  // Stills: the mean of the fit and the mirrored fit of the mirror image
  // (test-time augmentation; the predictor's errors are partly asymmetric).
  // On AFW's found faces it lowers the NME from X to Y (`toonface eval -m 2`).
  // Video does without it: it doubles the fit's cost.
  Landmarks fit_both_ways(const cv::Mat& gray, const cv::Rect& box) {
    const Landmarks direct = timed_fit(gray, box);
    cv::Mat mirrored;
    cv::flip(gray, mirrored, 1);
    const cv::Rect mirrored_box(gray.cols - box.x - box.width, box.y, box.width, box.height);
    const Landmarks m = timed_fit(mirrored, mirrored_box);
    Landmarks mean;
    for (int i = 0; i < kLandmarkCount; ++i) {
      const cv::Point2f& q = m.points_px[static_cast<size_t>(kMirroredPoint[i])];
      const cv::Point2f back(static_cast<float>(gray.cols - 1) - q.x, q.y);
      mean.points_px[static_cast<size_t>(i)] =
          0.5f * (direct.points_px[static_cast<size_t>(i)] + back);
    }
    return mean;
  }

  // A rotated candidate is fitted upright in a rotated copy of the image
  // (the predictor was trained on upright faces) and turned back.
  Landmarks fit_candidate(const cv::Mat& gray, const StillCandidate& candidate) {
    if (candidate.rotation_deg == 0) return fit_both_ways(gray, candidate.box_px);
    const cv::Point2f centre(gray.cols / 2.0f, gray.rows / 2.0f);
    const cv::Mat forward = cv::getRotationMatrix2D(centre, candidate.rotation_deg, 1.0);
    cv::Mat rotated;
    cv::warpAffine(gray, rotated, forward, gray.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    Landmarks l = fit_both_ways(rotated, candidate.box_in_rotated_px);
    cv::Mat back;
    cv::invertAffineTransform(forward, back);
    for (auto& p : l.points_px) {
      const double x =
          back.at<double>(0, 0) * p.x + back.at<double>(0, 1) * p.y + back.at<double>(0, 2);
      const double y =
          back.at<double>(1, 0) * p.x + back.at<double>(1, 1) * p.y + back.at<double>(1, 2);
      p = cv::Point2f(static_cast<float>(x), static_cast<float>(y));
    }
    return l;
  }

  // Confidence = product of: shape plausibility (Mahalanobis distance in the
  // PDM against its training 99th percentile), fit quality (the residual the
  // modes cannot explain, likewise), image contrast under the face and the
  // share of points inside the image.
  Checked check(const cv::Mat& gray, Landmarks raw) {
    Checked c;
    const cv::Rect2d bounds = landmark_bounds(raw);
    double confidence = ramp_down(-contrast_inside(gray, bounds), -kContrastFull, -kContrastNone);
    confidence *= ramp_down(-inside_share(raw, gray.size()), -0.9, -0.6);
    if (pdm_) {
      ShapeParams p = project(*pdm_, raw);
      const double d2 = mahalanobis2(*pdm_, p.modes);
      const double res = residual_rms(p);
      confidence *= ramp_down(d2, pdm_->mahalanobis2_p99, 3 * pdm_->mahalanobis2_p99);
      confidence *= ramp_down(res, pdm_->residual_rms_p99, 3 * pdm_->residual_rms_p99);
      p.modes = clamp_modes(*pdm_, settings_.clamp_sigma, std::move(p.modes));
      c.params = std::move(p);
    }
    c.raw = std::move(raw);
    c.confidence = confidence;
    return c;
  }

  Landmarks shape_of(const Checked& c) const {
    return c.params ? reconstruct(*pdm_, *c.params) : c.raw;
  }

  // The detector runs only here, in the worker: on the frame before (so the
  // frame loop never waits for it live), its boxes framing this frame's fit.
  std::optional<Checked> acquire(const cv::Mat& gray, const cv::Mat& small, double small_scale,
                                 std::uint64_t frame_sequence) {
    verifying_ = false;  // an answer taken here serves the acquisition
    std::optional<AcquisitionWorker::Answer> answer = take_answer();
    std::optional<Checked> found;
    if (answer) found = acquire_from(gray, *answer);
    if (!found) submit(small, small_scale, frame_sequence);
    return found;
  }

  // The largest face that fits: identity is then kept by tracking.
  std::optional<Checked> acquire_from(const cv::Mat& gray,
                                      const AcquisitionWorker::Answer& answer) {
    timing_.detect_ms = answer.detect_ms;
    for (const auto& [box, score] : answer.found_px) {
      if (score < 0) continue;
      Checked c = check(gray, timed_fit(gray, box));
      if (c.confidence < settings_.min_confidence) continue;
      from_shape_ = BoxFromShape::calibrate(box, landmark_bounds(c.raw));
      box_ = box;
      reset_filters();
      last_verified_us_ = std::nullopt;
      return c;
    }
    return std::nullopt;
  }

  // What verify() found: nothing to do, a face elsewhere to acquire (the
  // track is off every face), or a fit that replaces the track's.
  struct Verdict {
    std::optional<AcquisitionWorker::Answer> elsewhere;
    std::optional<Checked> reanchored;
  };

  // While tracking, once a second, the worker looks at a frame again (off
  // the frame loop, like acquisition). A fit in a box that is not on the
  // face any more (after a cut, or a head move too fast for the flow) still
  // looks like a face to the shape model, and the box never moves back:
  // on three held stills of video14 the track stayed where the first one
  // had the face, 110 px off the second one, at confidence 1. So:
  // - faces found, but nothing at all where the track is (not even a weak
  //   candidate): the track is dropped and the largest face acquired;
  // - a face found where the track is: it is fitted in the detector's box
  //   (moved as the track moved since the frame the worker saw) and, when
  //   that fit and the track's disagree by more than kReanchorDistance, it
  //   replaces the track's: a fit can also stick in the wrong shape on the
  //   right face (after a frame that mixes two images, as an interlaced
  //   camera gives at a cut), and the box from it then never frees it;
  // - a face the detector cannot see (turned away) is kept.
  Verdict verify(const cv::Mat& gray, const cv::Mat& small, double small_scale,
                 std::int64_t capture_time_us, std::uint64_t frame_sequence,
                 const Checked& tracked) {
    if (verifying_) {
      std::optional<AcquisitionWorker::Answer> answer = take_answer();
      if (!answer) return {};  // live: not ready yet
      verifying_ = false;
      const auto is_face = [](const FaceDetector::Scored& f) { return f.score >= 0; };
      if (std::none_of(answer->found_px.begin(), answer->found_px.end(), is_face)) return {};
      // Judged against the box the track had on the frame the worker saw.
      const cv::Rect then = verified_box_;
      const auto on_track = [&](const FaceDetector::Scored& f) {
        const cv::Rect& d = f.box;
        const cv::Point dc(d.x + d.width / 2, d.y + d.height / 2);
        const cv::Point tc(then.x + then.width / 2, then.y + then.height / 2);
        return then.contains(dc) || d.contains(tc);
      };
      const auto here = std::find_if(answer->found_px.begin(), answer->found_px.end(),
                                     [&](const auto& f) { return is_face(f) && on_track(f); });
      if (here != answer->found_px.end()) return {{}, reanchor(gray, here->box, then, tracked)};
      if (std::any_of(answer->found_px.begin(), answer->found_px.end(), on_track)) return {};
      return {std::move(answer), {}};
    }
    if (!last_verified_us_) last_verified_us_ = capture_time_us;
    if (capture_time_us - *last_verified_us_ < kVerifyIntervalUs || worker_.pending()) return {};
    last_verified_us_ = capture_time_us;
    submit(small, small_scale, frame_sequence);
    verifying_ = true;
    verified_box_ = box_;
    return {};
  }

  // The fit in `detected` (a detector box on the frame whose track box was
  // `then`), moved and scaled as the track's box has since, if it is
  // confident and far from `tracked`; then the track continues from it.
  std::optional<Checked> reanchor(const cv::Mat& gray, const cv::Rect& detected,
                                  const cv::Rect& then, const Checked& tracked) {
    // The track's motion since `then`: a zoom about its centre, then a shift.
    const double zoom = then.width > 0 ? static_cast<double>(box_.width) / then.width : 1.0;
    const cv::Point2d from(then.x + then.width / 2.0, then.y + then.height / 2.0);
    const cv::Point2d to(box_.x + box_.width / 2.0, box_.y + box_.height / 2.0);
    const cv::Matx23d motion(zoom, 0, to.x - zoom * from.x, 0, zoom, to.y - zoom * from.y);
    const cv::Rect box = move_box(detected, motion);
    Checked c = check(gray, timed_fit(gray, box));
    if (c.confidence < settings_.min_confidence) return std::nullopt;
    const auto& a = tracked.raw.points_px;
    const auto& b = c.raw.points_px;
    const double eyes = cv::norm(a[36] - a[45]);
    if (eyes <= 0) return std::nullopt;
    double sum = 0;
    for (int i = 0; i < kLandmarkCount; ++i)
      sum += cv::norm(a[static_cast<size_t>(i)] - b[static_cast<size_t>(i)]);
    if (sum / kLandmarkCount / eyes <= kReanchorDistance) return std::nullopt;
    from_shape_ = BoxFromShape::calibrate(box, landmark_bounds(c.raw));
    box_ = box;
    reset_filters();
    return c;
  }

  // The previous box moved with the face's flow (tracker/face_motion.hpp).
  // The box from the landmark bounds, framed as the detector framed them at
  // acquisition, is the fallback when the flow fails, and the anchor that
  // keeps the moved box from drifting off the face over a long track.
  cv::Rect box_for_next_fit(const FlowPyramid& pyramid, double small_scale) {
    const cv::Rect shape_box = from_shape_.apply(landmark_bounds(*previous_));
    if (previous_pyramid_.size != pyramid.size) return shape_box;
    const auto start = Clock::now();
    const std::optional<cv::Matx23d> m =
        face_motion(previous_pyramid_, pyramid, small_scale, *previous_);
    timing_.flow_ms += ms_since(start);
    if (!m) return shape_box;
    const cv::Rect moved = move_box(box_, *m);
    const double size_ratio = static_cast<double>(moved.width) / shape_box.width;
    const double offset =
        std::hypot((moved.x + moved.width / 2.0) - (shape_box.x + shape_box.width / 2.0),
                   (moved.y + moved.height / 2.0) - (shape_box.y + shape_box.height / 2.0)) /
        shape_box.width;
    if (std::abs(size_ratio - 1) > kMaxBoxDrift || offset > kMaxBoxDrift) return shape_box;
    return moved;
  }

  std::optional<AcquisitionWorker::Answer> take_answer() {
    if (!settings_.deterministic_acquisition) return worker_.poll();
    const auto start = Clock::now();
    auto answer = worker_.wait();
    timing_.wait_ms += ms_since(start);
    return answer;
  }

  // Never below kMinDetectWidthPx: dlib's 80 px window would miss the
  // faces of a 320x240 clip at half size.
  double small_frame_scale(const cv::Mat& gray) const {
    return std::max(settings_.detect_scale, std::min(1.0, kMinDetectWidthPx / gray.cols));
  }

  void submit(const cv::Mat& small, double small_scale, std::uint64_t frame_sequence) {
    if (worker_.pending()) return;
    // The worker keeps its own copy: the flow pyramid may share `small`'s pixels.
    worker_.submit(small.clone(), small_scale, frame_sequence);
  }

  void lose() {
    // The next face may be someone else: calibrate the neutral face afresh.
    if (estimator_) estimator_->reset_user();
    previous_.reset();
    reset_filters();
  }

  void reset_filters() { filters_.clear(); }

  // Filters each model parameter; without a shape model, the raw points.
  Landmarks smooth(const Checked& c, double dt_s) {
    if (!c.params || settings_.rigid_filter.min_cutoff_hz <= 0 || dt_s <= 0) {
      if (c.params && filters_.empty()) seed_filters(*c.params);
      return shape_of(c);
    }
    if (filters_.empty()) {
      seed_filters(*c.params);
      return shape_of(c);
    }
    ShapeParams p = *c.params;
    const double scale = p.rigid.scale;
    size_t k = 0;
    const double log_scale = filters_[k++].filter(std::log(scale), dt_s);
    p.rigid.scale = std::exp(log_scale);
    // Unwrap the angle against the filter's state so +-pi does not jump.
    p.rigid.rotation_rad = filters_[k++].filter(p.rigid.rotation_rad, dt_s);
    // Position in face sizes of the track's first frame: a constant unit,
    // so the raw scale's jitter does not pass into the position.
    p.rigid.tx_px = filters_[k++].filter(p.rigid.tx_px / filter_scale_, dt_s) * filter_scale_;
    p.rigid.ty_px = filters_[k++].filter(p.rigid.ty_px / filter_scale_, dt_s) * filter_scale_;
    for (size_t m = 0; m < p.modes.size(); ++m) {
      const double sigma = std::sqrt(pdm_->variances[m]);
      p.modes[m] = filters_[k++].filter(p.modes[m] / sigma, dt_s) * sigma;
    }
    for (double& r : p.residual) r = filters_[k++].filter(r * 10.0, dt_s) / 10.0;
    return reconstruct(*pdm_, p);
  }

  void seed_filters(const ShapeParams& p) {
    filters_.clear();
    for (int i = 0; i < 4; ++i) filters_.emplace_back(settings_.rigid_filter);
    for (size_t m = 0; m < p.modes.size() + kShapeDims; ++m)
      filters_.emplace_back(settings_.shape_filter);
    filter_scale_ = p.rigid.scale;
    size_t k = 0;
    filters_[k++].filter(std::log(filter_scale_), 0);
    filters_[k++].filter(p.rigid.rotation_rad, 0);
    filters_[k++].filter(p.rigid.tx_px / filter_scale_, 0);
    filters_[k++].filter(p.rigid.ty_px / filter_scale_, 0);
    for (size_t m = 0; m < p.modes.size(); ++m)
      filters_[k++].filter(p.modes[m] / std::sqrt(pdm_->variances[m]), 0);
    for (double r : p.residual) filters_[k++].filter(r * 10.0, 0);
  }

  HeadPose neutralise(HeadPose pose) {
    if (settings_.neutral_pose_frames <= 0) return pose;
    if (static_cast<int>(neutral_samples_.size()) < settings_.neutral_pose_frames) {
      neutral_samples_.push_back(pose);
      if (static_cast<int>(neutral_samples_.size()) == settings_.neutral_pose_frames) {
        auto median = [&](double HeadPose::*angle) {
          std::vector<double> v;
          for (const HeadPose& s : neutral_samples_) v.push_back(s.*angle);
          std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
          return v[v.size() / 2];
        };
        neutral_ = HeadPose{median(&HeadPose::yaw_deg), median(&HeadPose::pitch_deg),
                            median(&HeadPose::roll_deg)};
      }
    }
    pose.yaw_deg -= neutral_.yaw_deg;
    pose.pitch_deg -= neutral_.pitch_deg;
    pose.roll_deg -= neutral_.roll_deg;
    return pose;
  }

  Face make_face(const cv::Mat& gray, const cv::Rect& box, const Landmarks& landmarks) {
    Face face;
    face.box_px = box;
    face.landmarks = landmarks;
    const auto estimate_start = Clock::now();
    if (face3d_ && settings_.pose_estimator == PoseEstimator::kPnp) {
      face.pose = estimate_pose_pnp(*face3d_, landmarks, gray.size(),
                                    settings_.focal_width_ratio * gray.cols);
    } else {
      face.pose = estimate_pose(landmarks, mapping_);
    }
    timing_.estimate_ms += ms_since(estimate_start);
    return face;
  }

  Expression still_expression(const cv::Mat& gray, const Face& face) {
    return estimator_ ? estimator_->estimate_still(gray, face.landmarks, face.pose)
                      : measure_expression(face.landmarks);
  }

  LandmarkFitter fitter_;
  PoseMapping mapping_;
  std::optional<PointDistributionModel> pdm_;
  std::optional<FaceModel3d> face3d_;
  StillDetector still_detector_;
  std::optional<ExpressionEstimator> estimator_;
  TrackerSettings settings_;

  std::optional<Landmarks> previous_;  // the last raw fit while tracking
  cv::Rect box_;
  std::optional<std::int64_t> last_verified_us_;  // the track's last check by the detector
  bool verifying_ = false;                        // that check's answer is awaited
  cv::Rect verified_box_;         // the track's box on the frame that check looks at
  FlowPyramid previous_pyramid_;  // the previous frame's, at small_frame_scale
  BoxFromShape from_shape_;
  std::optional<std::int64_t> last_time_us_;
  std::vector<OneEuroFilter> filters_;
  double filter_scale_ = 1;  // the shape's scale when the filters were seeded
  std::vector<HeadPose> neutral_samples_;
  HeadPose neutral_;
  TrackTiming timing_;
  AcquisitionWorker worker_;  // last: its thread stops before the rest goes
};

}  // namespace

Result<std::unique_ptr<FaceTracker>> FaceTracker::create(const TrackerSettings& settings) {
  if (!(settings.detect_scale > 0 && settings.detect_scale <= 1)) {
    return Error{"tracker settings: detect_scale " + std::to_string(settings.detect_scale) +
                 " is outside (0, 1]"};
  }
  if (!(settings.min_confidence >= 0 && settings.min_confidence < 1)) {
    return Error{"tracker settings: min_confidence must be in [0, 1)"};
  }
  PoseMapping mapping;
  if (!settings.pose_model_path.empty()) {
    Result<PoseModel> model = load_pose_model(settings.pose_model_path);
    if (!model) return model.error();
    mapping = model->mapping;
  }
  std::optional<PointDistributionModel> pdm;
  if (!settings.pdm_path.empty()) {
    Result<PointDistributionModel> loaded = load_pdm(settings.pdm_path);
    if (!loaded) return loaded.error();
    pdm = std::move(loaded).value();
  }
  std::optional<FaceModel3d> face3d;
  if (!settings.face3d_path.empty()) {
    Result<FaceModel3d> loaded = load_face_model_3d(settings.face3d_path);
    if (!loaded) return loaded.error();
    face3d = std::move(loaded).value();
  }
  Result<StillDetector> still = StillDetector::create(settings.box_mapping_path);
  if (!still) return still.error();
  Result<LandmarkFitter> fitter = LandmarkFitter::load(settings.shape_model_path);
  if (!fitter) return fitter.error();
  std::optional<ExpressionEstimator> estimator;
  if (!settings.smile_model_path.empty()) {
    Result<ExpressionEstimator> loaded = ExpressionEstimator::load(
        ExpressionModelPaths{settings.smile_model_path, settings.emotion_model_path});
    if (!loaded) return loaded.error();
    estimator = std::move(loaded).value();
  }
  return std::unique_ptr<FaceTracker>(
      new DlibFaceTracker(std::move(fitter).value(), mapping, std::move(pdm), std::move(face3d),
                          std::move(still).value(), std::move(estimator), settings));
}

}  // namespace toonface::tracker
