// Per-stage timing samples. Each thread owns the StageTimes it writes; they
// are read after the thread has been joined.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

namespace toonface::daemon {

class StageTimes {
 public:
  void add_ms(double ms) { samples_ms_.push_back(ms); }
  std::size_t count() const { return samples_ms_.size(); }
  const std::vector<double>& samples_ms() const { return samples_ms_; }

  // q in [0, 1]; nearest-rank quantile. 0 when empty.
  double quantile_ms(double q) const {
    if (samples_ms_.empty()) return 0;
    std::vector<double> sorted = samples_ms_;
    std::sort(sorted.begin(), sorted.end());
    const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
    return sorted[std::clamp<std::size_t>(rank, 1, sorted.size()) - 1];
  }
  double median_ms() const { return quantile_ms(0.5); }
  double p99_ms() const { return quantile_ms(0.99); }

 private:
  std::vector<double> samples_ms_;
};

class ScopedTimer {
 public:
  explicit ScopedTimer(StageTimes* times) : times_(times), start_(Clock::now()) {}
  ~ScopedTimer() {
    times_->add_ms(std::chrono::duration<double, std::milli>(Clock::now() - start_).count());
  }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  using Clock = std::chrono::steady_clock;
  StageTimes* times_;
  Clock::time_point start_;
};

}  // namespace toonface::daemon
