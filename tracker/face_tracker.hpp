// Face detection, 68-point landmark fitting, head pose and expression.
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "common/one_euro.hpp"
#include "common/result.hpp"
#include "tracker/face.hpp"

namespace toonface::tracker {

enum class PoseEstimator { kGeometric, kPnp };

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
  // The point distribution model (models/pdm_68.json). Empty: no shape model,
  // so no clamping, no parameter-space smoothing and only the image checks
  // for failure (e.g. for training the model itself).
  std::string pdm_path;
  // The 3D mean face for the PnP pose (models/face3d_68.json). Empty: the
  // geometric estimator is used whatever `pose_estimator` says.
  std::string face3d_path;
  // Still images: the fitted mapping of the OpenCV cascades' boxes onto
  // dlib-like boxes (models/box_mapping.json). Empty: dlib's detector only
  // (upright and rotated copies).
  std::string box_mapping_path;
  // PnP: the one whose slope against the CLM references of the webcam clips
  // is near 1 on every axis (docs/pose.md, `toonface eval -m 10`).
  PoseEstimator pose_estimator = PoseEstimator::kPnp;
  // PnP camera: focal length = this x the image width (a typical webcam's
  // horizontal field of view is ~55 deg, i.e. f ~ 1.0 x width).
  double focal_width_ratio = 1.0;
  // Video: the smallest face (detector box width, frame pixels) the
  // acquisition looks for, whatever the frame size (tracker/face_search.hpp).
  // Halving it makes a search that finds nothing about 4x as long.
  double min_face_px = 40;
  // Video: the detector runs in a worker thread. true (replays, tests):
  // track() waits for the detection of the frame it is given, so results do
  // not depend on machine speed (the once-a-second check of a track is used
  // on the frame after the one it looked at, as live). false (live camera):
  // track() never waits; it reports tracked:false until the worker answers.
  bool deterministic_acquisition = true;
  // Shape modes are clamped to +-this many standard deviations.
  double clamp_sigma = 3.0;
  // A frame whose confidence is below this loses the track (re-acquire).
  double min_confidence = 0.3;
  // One Euro filters (Casiez et al. 2012) on the model parameters: rigid =
  // log scale, rotation, translation in face radii; non-rigid = modes in
  // standard deviations (and the residual). min_cutoff_hz <= 0: no smoothing.
  OneEuroSettings rigid_filter{.min_cutoff_hz = 1.0, .beta = 1.0, .d_cutoff_hz = 1.0};
  OneEuroSettings shape_filter{.min_cutoff_hz = 1.0, .beta = 1.0, .d_cutoff_hz = 1.0};
  // Per-user neutral pose: the median yaw, pitch and roll of the first this
  // many tracked frames is taken as the user's "looking at the screen" pose
  // and subtracted from then on. 0: off (raw camera-relative angles).
  int neutral_pose_frames = 0;
};

// Where one track() call spent its time, for the benchmark.
struct TrackTiming {
  double detect_ms = 0;     // the detector's run (in the worker) whose answer this call used
  double flow_ms = 0;       // tracking: the face's motion since the previous frame
  double landmarks_ms = 0;  // the shape predictor
  double estimate_ms = 0;   // pose and expression from the landmarks
  double wait_ms = 0;       // deterministic_acquisition: time spent waiting for the worker
};

// How find_faces() reads a still.
enum class StillFraming {
  kFindFaces,  // any photo: every face the detectors find
  // The image is one face, framed however its maker cut it (tight crops of
  // face data sets, `track-image --assume-face`): the fitter's box is
  // searched for (tracker/still_finder.hpp).
  kCropIsTheFace,
  // The image is one face framed as GENKI-4K's crops are: one fixed box.
  // The trainers use it on GENKI (the models were fitted on these fits).
  kGenkiCrop,
};

// Not thread-safe: one thread (the track thread, or a CLI command) owns a
// tracker. Models are loaded once, in create().
class FaceTracker {
 public:
  // Errors name the model file and the problem ("...: wrong format version 3, expected 1").
  static Result<std::unique_ptr<FaceTracker>> create(const TrackerSettings& settings);
  virtual ~FaceTracker() = default;

  // Still images: every face found, largest first (kFindFaces), or the one
  // face the image is (exactly one). `gray` is CV_8UC1.
  virtual std::vector<Face> find_faces(const cv::Mat& gray, StillFraming framing) = 0;

  // Video: the next frame of a sequence. `gray` is CV_8UC1. Acquires the
  // largest face (detector in a worker thread), then fits each frame from
  // the previous frame's shape and keeps that face until it is lost (low
  // confidence), then acquires again.
  virtual FaceState track(const cv::Mat& gray, std::int64_t capture_time_us,
                          std::uint64_t frame_sequence) = 0;

  // The cost of the last track() call.
  virtual TrackTiming last_timing() const = 0;

  // Video: forget this user's rest (eye, brow and mouth baselines, the
  // neutral pose) and estimate it again from the next frames, e.g. when
  // the user asks (SIGUSR1). Same thread as track().
  virtual void recalibrate() = 0;
};

}  // namespace toonface::tracker
