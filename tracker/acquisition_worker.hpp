// Runs the face search off the frame loop: the tracker hands it a frame and
// the passes to run (tracker/face_search.hpp) and picks the answer up later.
// Its threads run at the process's priority: at a lower one (10 nice levels
// down), a saturated machine (the emulated V4L2 test guest) starved the
// once-a-second check of a track, which then stayed stuck after a cut for
// longer than the 8 s the test allows.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <thread>
#include <vector>

#include "tracker/face_search.hpp"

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
    int passes_run = 0;
  };

  AcquisitionWorker();
  ~AcquisitionWorker();  // stops and joins the worker thread
  AcquisitionWorker(const AcquisitionWorker&) = delete;
  AcquisitionWorker& operator=(const AcquisitionWorker&) = delete;

  // Caller thread. Never blocks on the detector. Returns false (and ignores
  // the frame) while an earlier request is still pending or unanswered.
  // Requires `gray` CV_8UC1, not shared with the caller (the worker reads it
  // later); `passes` non-empty. stop_at_first_face: see FaceSearch::run.
  bool submit(cv::Mat gray, std::vector<ScanPass> passes, bool stop_at_first_face,
              std::uint64_t frame_sequence);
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
  FaceSearch search_;  // used by the worker thread only
  struct Request {
    cv::Mat gray;
    std::vector<ScanPass> passes;
    bool stop_at_first_face = true;
    std::uint64_t frame_sequence = 0;
  };
  std::optional<Request> request_;
  bool busy_ = false;  // a request is queued or being worked on
  std::optional<Answer> answer_;
  std::jthread thread_;  // last: starts after the members above exist
};

}  // namespace toonface::tracker
