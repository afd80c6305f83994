// Face detection, 68-point landmark fitting, head pose and expression.
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "tracker/face.hpp"

namespace toonface::tracker {

struct TrackerSettings {
  // dlib's 68-point ERT model (from Debian's libdlib-data).
  std::string shape_model_path = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
  // The geometric pose mapping fitted on GENKI-4K (models/pose_geometric.json).
  // Empty: an uncalibrated built-in mapping (roll is exact, yaw and pitch
  // rough), e.g. for training the mapping itself.
  std::string pose_model_path;
  // The expression models (models/smile_svm.json, models/emotion_svm.json).
  // An empty smile path: the geometric measures alone (smile from mouth
  // shape, uniform emotions), e.g. for training the models themselves.
  std::string smile_model_path;
  std::string emotion_model_path;
  // Video: detect on a frame scaled by this factor (0 < s <= 1).
  double detect_scale = 0.5;
  // Video: run the detector every this many frames (>= 1). In between, the
  // box comes from the previous frame's landmarks, which saves the detector's
  // ~6 ms but lags fast head turns (on video14 the yaw's correlation with the
  // CLM reference falls from 0.84 at 1 to 0.2 at 10), hence 1.
  int redetect_every_frames = 1;
};

// Where one track() call spent its time, for the benchmark.
struct TrackTiming {
  double detect_ms = 0;     // 0 when the call did not run the detector
  double landmarks_ms = 0;  // the shape predictor
  double estimate_ms = 0;   // pose and expression from the landmarks
};

// Not thread-safe: one thread (the track thread, or a CLI command) owns a
// tracker. Models are loaded once, in create().
class FaceTracker {
 public:
  // Errors name the model file and the problem ("...: wrong format version 3, expected 1").
  static Result<std::unique_ptr<FaceTracker>> create(const TrackerSettings& settings);
  virtual ~FaceTracker() = default;

  // Still images: every face found, largest first. `gray` is CV_8UC1.
  // assume_face: the whole image is the face box (tight crops like GENKI's).
  virtual std::vector<Face> find_faces(const cv::Mat& gray, bool assume_face) = 0;

  // Video: the next frame of a sequence. `gray` is CV_8UC1.
  virtual FaceState track(const cv::Mat& gray, std::int64_t capture_time_us,
                          std::uint64_t frame_sequence) = 0;

  // The cost of the last track() call.
  virtual TrackTiming last_timing() const = 0;
};

}  // namespace toonface::tracker
