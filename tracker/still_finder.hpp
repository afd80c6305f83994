// Faces in still images: candidates from several detectors
// (tracker/still_detector.hpp), each fitted, judged by the shape model and
// kept once per person.
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "tracker/face.hpp"
#include "tracker/face_tracker.hpp"
#include "tracker/still_detector.hpp"
#include "tracker/tracker_models.hpp"

namespace toonface::tracker {

// Keeps no state between images. Not thread-safe (the detector's cascades
// keep scratch buffers): one thread owns a finder.
class StillFaceFinder {
 public:
  // Requires `models` non-null.
  StillFaceFinder(std::shared_ptr<const TrackerModels> models, StillDetector detector,
                  const TrackerSettings& settings);

  // FaceTracker::find_faces (tracker/face_tracker.hpp).
  std::vector<Face> find_faces(const cv::Mat& gray, bool assume_face);

  // The last find_faces() call's fitting and estimating time.
  TrackTiming last_timing() const { return timing_; }

 private:
  Landmarks timed_fit(const cv::Mat& gray, const cv::Rect& box);
  Landmarks fit_both_ways(const cv::Mat& gray, const cv::Rect& box);
  Landmarks fit_candidate(const cv::Mat& gray, const StillCandidate& candidate);
  Face make_face(const cv::Mat& gray, const cv::Rect& box, const Landmarks& landmarks);

  std::shared_ptr<const TrackerModels> models_;
  StillDetector detector_;
  TrackerSettings settings_;
  TrackTiming timing_;
};

}  // namespace toonface::tracker
