#include "tracker/acquisition_worker.hpp"

#include <cmath>

#include "common/stopwatch.hpp"

namespace toonface::tracker {

AcquisitionWorker::AcquisitionWorker() : thread_([this](std::stop_token stop) { run(stop); }) {}

AcquisitionWorker::~AcquisitionWorker() {
  thread_.request_stop();
  wake_.notify_all();
}

bool AcquisitionWorker::submit(cv::Mat small, double scale, std::uint64_t frame_sequence) {
  {
    std::lock_guard lock(mutex_);
    if (busy_ || answer_) return false;
    request_ = std::move(small);
    request_scale_ = scale;
    request_sequence_ = frame_sequence;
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
    cv::Mat image;
    double scale = 1;
    std::uint64_t sequence = 0;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, stop, [this] { return request_.has_value(); });
      if (stop.stop_requested()) return;
      image = std::move(*request_);
      request_.reset();
      scale = request_scale_;
      sequence = request_sequence_;
    }
    const Stopwatch detect_time;
    const std::vector<FaceDetector::Scored> found = detector_.detect_scored(image, 0, kWeakScore);
    const double detect_ms = detect_time.elapsed_ms();
    const double s = 1.0 / scale;
    Answer answer{sequence, {}, detect_ms};
    for (const FaceDetector::Scored& f : found) {
      const cv::Rect& b = f.box;
      answer.found_px.push_back(
          {cv::Rect(static_cast<int>(std::lround(b.x * s)), static_cast<int>(std::lround(b.y * s)),
                    static_cast<int>(std::lround(b.width * s)),
                    static_cast<int>(std::lround(b.height * s))),
           f.score});
    }
    {
      std::lock_guard lock(mutex_);
      answer_ = std::move(answer);
      busy_ = false;
    }
    wake_.notify_all();
  }
}

}  // namespace toonface::tracker
