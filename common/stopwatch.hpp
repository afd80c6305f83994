// Elapsed wall time on the steady clock, for per-stage timings.
#pragma once

#include <chrono>

namespace toonface {

// Starts when made. A value type; any thread.
class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double elapsed_ms() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_)
        .count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace toonface
