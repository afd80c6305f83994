// Runs the face detector off the frame loop: the tracker hands it a
// downscaled frame and picks the answer up later.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <thread>
#include <vector>

#include "tracker/detector.hpp"

namespace toonface::tracker {

class AcquisitionWorker {
 public:
  static constexpr double kWeakScore = -0.5;

  struct Answer {
    std::uint64_t frame_sequence = 0;
    // Full-frame pixels, largest first. Faces have score >= 0; weaker
    // candidates (score >= kWeakScore) are enough to confirm a face the
    // tracker already follows, never to acquire one.
    std::vector<FaceDetector::Scored> found_px;
    double detect_ms = 0;  // the detector's run time, in the worker
  };

  AcquisitionWorker();
  ~AcquisitionWorker();  // stops and joins the worker thread
  AcquisitionWorker(const AcquisitionWorker&) = delete;
  AcquisitionWorker& operator=(const AcquisitionWorker&) = delete;

  // Caller thread. Never blocks on the detector. Returns false (and ignores
  // the frame) while an earlier request is still pending or unanswered.
  // `small` is CV_8UC1, the frame scaled by `scale`; the worker keeps it.
  bool submit(cv::Mat small, double scale, std::uint64_t frame_sequence);
  // Caller thread. The answer to the pending request, if it is ready.
  std::optional<Answer> poll();
  // Caller thread. Blocks until the pending request is answered; nullopt
  // when nothing is pending.
  std::optional<Answer> wait();
  bool pending() const;

 private:
  void run(std::stop_token stop);

  mutable std::mutex mutex_;
  std::condition_variable_any wake_;
  FaceDetector detector_;  // used by the worker thread only
  std::optional<cv::Mat> request_;
  double request_scale_ = 1;
  std::uint64_t request_sequence_ = 0;
  bool busy_ = false;  // a request is queued or being worked on
  std::optional<Answer> answer_;
  std::jthread thread_;  // last: starts after the members above exist
};

}  // namespace toonface::tracker
