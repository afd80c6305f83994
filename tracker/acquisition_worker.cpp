#include "tracker/acquisition_worker.hpp"

#include "common/check.hpp"
#include "common/stopwatch.hpp"

namespace toonface::tracker {

AcquisitionWorker::AcquisitionWorker() : thread_([this](std::stop_token stop) { run(stop); }) {}

AcquisitionWorker::~AcquisitionWorker() {
  thread_.request_stop();
  wake_.notify_all();
}

bool AcquisitionWorker::submit(cv::Mat gray, std::vector<ScanPass> passes, bool stop_at_first_face,
                               std::uint64_t frame_sequence) {
  TOONFACE_CHECK(gray.type() == CV_8UC1 && !passes.empty(),
                 "AcquisitionWorker::submit needs a grey frame and passes");
  {
    std::lock_guard lock(mutex_);
    if (busy_ || answer_) return false;
    request_ = Request{std::move(gray), std::move(passes), stop_at_first_face, frame_sequence};
    busy_ = true;
  }
  wake_.notify_all();
  return true;
}

std::optional<AcquisitionWorker::Answer> AcquisitionWorker::poll() {
  std::lock_guard lock(mutex_);
  std::optional<Answer> out = std::move(answer_);
  answer_.reset();
  return out;
}

std::optional<AcquisitionWorker::Answer> AcquisitionWorker::wait() {
  std::unique_lock lock(mutex_);
  if (!busy_ && !answer_) return std::nullopt;
  wake_.wait(lock, [this] { return answer_.has_value(); });
  std::optional<Answer> out = std::move(answer_);
  answer_.reset();
  return out;
}

bool AcquisitionWorker::pending() const {
  std::lock_guard lock(mutex_);
  return busy_ || answer_.has_value();
}

void AcquisitionWorker::run(std::stop_token stop) {
  while (true) {
    Request request;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, stop, [this] { return request_.has_value(); });
      if (stop.stop_requested()) return;
      request = std::move(*request_);
      request_.reset();
    }
    const Stopwatch detect_time;
    FaceSearch::Result found =
        search_.run(request.gray, request.passes, request.stop_at_first_face, kWeakScore);
    Answer answer{request.frame_sequence, std::move(found.found_px), detect_time.elapsed_ms(),
                  found.passes_run};
    {
      std::lock_guard lock(mutex_);
      answer_ = std::move(answer);
      busy_ = false;
    }
    wake_.notify_all();
  }
}

}  // namespace toonface::tracker
