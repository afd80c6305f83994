// Faces in still images: candidates from several detectors
// (tracker/still_detector.hpp), each fitted, judged by the shape model and
// kept once per person.
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <vector>

#include "tracker/detector.hpp"
#include "tracker/face.hpp"
#include "tracker/face_tracker.hpp"
#include "tracker/still_detector.hpp"
#include "tracker/tracker_models.hpp"

namespace toonface::tracker {

// The box a crop framed as GENKI-4K's are is fitted in: dlib's box in such
// crops, as fractions of the crop.
cv::Rect genki_crop_box(const cv::Size& crop);

// Keeps no state between images. Not thread-safe (the detector's cascades
// keep scratch buffers): one thread owns a finder.
class StillFaceFinder {
 public:
  // Requires `models` non-null.
  StillFaceFinder(std::shared_ptr<const TrackerModels> models, StillDetector detector,
                  const TrackerSettings& settings);

  // FaceTracker::find_faces (tracker/face_tracker.hpp). kCropIsTheFace
  // fits in the best window dlib's HOG detector finds in the crop padded
  // with its own border (weak windows count, but only of a face's size and
  // place in a crop), else in GENKI's framing; both ways (mirrored too), as
  // detected faces are. kGenkiCrop fits once in GENKI's framing.
  std::vector<Face> find_faces(const cv::Mat& gray, StillFraming framing);

  // The last find_faces() call's fitting and estimating time.
  TrackTiming last_timing() const { return timing_; }

 private:
  std::optional<cv::Rect> search_crop_box(const cv::Mat& padded, const cv::Size& crop,
                                          const cv::Point& offset);
  Landmarks timed_fit(const cv::Mat& gray, const cv::Rect& box);
  Landmarks fit_both_ways(const cv::Mat& gray, const cv::Rect& box);
  Landmarks fit_candidate(const cv::Mat& gray, const StillCandidate& candidate);
  Face make_face(const cv::Mat& gray, const cv::Rect& box, const Landmarks& landmarks);

  std::shared_ptr<const TrackerModels> models_;
  StillDetector detector_;
  FaceDetector crop_detector_;
  TrackerSettings settings_;
  TrackTiming timing_;
};

}  // namespace toonface::tracker
