// FaceTracker: the still finder and the video tracker over one set of models.
#include "tracker/face_tracker.hpp"

#include "tracker/still_detector.hpp"
#include "tracker/still_finder.hpp"
#include "tracker/tracker_models.hpp"
#include "tracker/video_tracker.hpp"

namespace toonface::tracker {
namespace {

class DlibFaceTracker final : public FaceTracker {
 public:
  DlibFaceTracker(std::shared_ptr<const TrackerModels> models, StillDetector detector,
                  const TrackerSettings& settings)
      : stills_(models, std::move(detector), settings), video_(models, settings) {}

  std::vector<Face> find_faces(const cv::Mat& gray, StillFraming framing) override {
    std::vector<Face> faces = stills_.find_faces(gray, framing);
    timing_ = stills_.last_timing();
    return faces;
  }

  FaceState track(const cv::Mat& gray, std::int64_t capture_time_us,
                  std::uint64_t frame_sequence) override {
    FaceState state = video_.track(gray, capture_time_us, frame_sequence);
    timing_ = video_.last_timing();
    return state;
  }

  TrackTiming last_timing() const override { return timing_; }

  void recalibrate() override { video_.recalibrate(); }

 private:
  StillFaceFinder stills_;
  VideoTracker video_;
  TrackTiming timing_;  // of the last call, still or video
};

}  // namespace

Result<std::unique_ptr<FaceTracker>> FaceTracker::create(const TrackerSettings& settings) {
  if (!(settings.min_face_px >= 8)) {
    return Error{"tracker settings: min_face_px " + std::to_string(settings.min_face_px) +
                 " is below 8"};
  }
  if (!(settings.min_confidence >= 0 && settings.min_confidence < 1)) {
    return Error{"tracker settings: min_confidence must be in [0, 1)"};
  }
  // The cascades first, then the models: with the fitter's trees allocated
  // after the cascades, a video fit measured 1.13-1.20 ms; allocated before,
  // 1.31-1.42 ms (same machine code, `toonface eval -m 8`, alternating
  // runs). Presumably where the heap puts the trees; not investigated further.
  Result<StillDetector> still = StillDetector::create(settings.box_mapping_path);
  if (!still) return still.error();
  Result<std::shared_ptr<const TrackerModels>> models = load_tracker_models(settings);
  if (!models) return models.error();
  return std::unique_ptr<FaceTracker>(
      new DlibFaceTracker(std::move(models).value(), std::move(still).value(), settings));
}

}  // namespace toonface::tracker
