// The One Euro filter (Casiez, Roussel & Vogel, "1 Euro Filter: A Simple
// Speed-based Low-pass Filter for Noisy Input in Interactive Systems",
// CHI 2012): a first-order low-pass whose cutoff rises with the signal's
// speed, so a still signal is smoothed hard and a fast one passes with
// little lag.
#pragma once

namespace toonface {

struct OneEuroSettings {
  double min_cutoff_hz = 1.0;  // cutoff at rest: lower = less jitter, more lag
  double beta = 0.0;           // cutoff gain per unit/s of speed: higher = less lag
  double d_cutoff_hz = 1.0;    // cutoff of the speed estimate
};

// One scalar signal. Not thread-safe; a value type.
class OneEuroFilter {
 public:
  explicit OneEuroFilter(OneEuroSettings settings = {}) : settings_(settings) {}

  // Requires dt_s > 0 after the first call (the first value passes through).
  double filter(double value, double dt_s);
  void reset() { initialised_ = false; }

 private:
  OneEuroSettings settings_;
  bool initialised_ = false;
  double value_ = 0;
  double speed_ = 0;
};

}  // namespace toonface
