// Video: acquire a face with the detector (in a worker thread), then follow
// it from frame to frame by fitting each frame from the previous one, until
// it is lost.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <optional>

#include "tracker/acquisition_worker.hpp"
#include "tracker/expression_estimator.hpp"
#include "tracker/face.hpp"
#include "tracker/face_motion.hpp"
#include "tracker/face_tracker.hpp"
#include "tracker/fit_check.hpp"
#include "tracker/neutral_pose.hpp"
#include "tracker/shape_smoother.hpp"
#include "tracker/tracker_models.hpp"

namespace toonface::tracker {

// How a detector box sits relative to the landmarks fitted in it: turns the
// previous frame's landmarks back into a detector-like box.
struct BoxFromShape {
  double centre_dx = 0, centre_dy = 0;  // in units of the landmark bounds' size
  double width_scale = 1, height_scale = 1;

  static BoxFromShape calibrate(const cv::Rect& box, const cv::Rect2d& shape);
  cv::Rect apply(const cv::Rect2d& shape) const;
};

// One sequence of frames. Not thread-safe: one thread (the track thread, or
// a CLI command) owns it. Its acquisition worker thread stops when it goes.
class VideoTracker {
 public:
  // Requires `models` non-null.
  VideoTracker(std::shared_ptr<const TrackerModels> models, const TrackerSettings& settings);

  // FaceTracker::track (tracker/face_tracker.hpp).
  FaceState track(const cv::Mat& gray, std::int64_t capture_time_us, std::uint64_t frame_sequence);

  // The cost of the last track() call.
  TrackTiming last_timing() const { return timing_; }

  // FaceTracker::recalibrate.
  void recalibrate();

 private:
  // A fit with the box it was made in.
  struct Fit {
    CheckedFit checked;
    cv::Rect box_px;
    BoxFromShape from_shape;  // how the detector framed this face when it was acquired
  };
  // The face followed, from its acquisition until it is lost.
  struct Track {
    Landmarks last_fit;  // the previous frame's raw fit
    cv::Rect box_px;     // the box it was fitted in
    BoxFromShape from_shape;
  };
  // The detector's once-a-second look at the followed face (verify()).
  struct Verification {
    std::optional<std::int64_t> last_us;  // when it last looked
    bool awaiting = false;                // its answer is awaited
    cv::Rect box_then_px;                 // the track's box on the frame it looks at
  };
  // What verify() found: nothing to do, a face elsewhere to acquire (the
  // track is off every face), or a fit that replaces the track's.
  struct Verdict {
    std::optional<AcquisitionWorker::Answer> elsewhere;
    std::optional<Fit> reanchored;
  };

  CheckedFit fit_and_check(const cv::Mat& gray, const cv::Rect& box);
  Fit follow(const cv::Mat& gray, const FlowPyramid& pyramid);
  cv::Rect box_for_next_fit(const FlowPyramid& pyramid);
  std::optional<Fit> acquire(const cv::Mat& gray, std::uint64_t frame_sequence);
  std::optional<Fit> acquire_from(const cv::Mat& gray, const AcquisitionWorker::Answer& answer);
  Verdict verify(const cv::Mat& gray, std::int64_t capture_time_us, std::uint64_t frame_sequence,
                 const Fit& tracked);
  std::optional<Fit> reanchor(const cv::Mat& gray, const cv::Rect& detected, const cv::Rect& then,
                              const Fit& tracked);
  std::optional<AcquisitionWorker::Answer> take_answer();
  const std::vector<ScanPass>& passes_for(cv::Size frame);
  void submit(const cv::Mat& gray, std::vector<ScanPass> passes, bool stop_at_first_face,
              std::uint64_t frame_sequence);
  // This frame's pyramid in the view that serves the face now in `box_px`:
  // `current` (this frame in the track's view) when that view still serves.
  FlowPyramid next_pyramid(const cv::Mat& gray, std::optional<FlowPyramid> current,
                           const cv::Rect& box_px);
  void lose();

  const std::shared_ptr<const TrackerModels> models_;
  const TrackerSettings settings_;

  std::optional<Track> track_;
  Verification verification_;
  FlowPyramid previous_pyramid_;  // the previous frame's, in the track's view
  std::vector<ScanPass> passes_;  // the face search's, for frames of passes_size_
  cv::Size passes_size_;
  std::optional<std::int64_t> last_time_us_;
  ShapeSmoother smoother_;
  NeutralPose neutral_pose_;
  std::optional<ExpressionEstimator> expression_;  // this user's calibration
  TrackTiming timing_;
  AcquisitionWorker worker_;  // last: its thread stops before the rest goes
};

}  // namespace toonface::tracker
