#include "common/one_euro.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace toonface {
namespace {

constexpr double kDt = 1.0 / 30;

TEST(OneEuro, FirstValuePassesThrough) {
  OneEuroFilter f({.min_cutoff_hz = 1.0, .beta = 0.0, .d_cutoff_hz = 1.0});
  EXPECT_DOUBLE_EQ(f.filter(3.5, kDt), 3.5);
}

// At rest the filter is a low-pass at min_cutoff_hz: white noise comes out
// several times weaker.
TEST(OneEuro, SmoothsNoiseAtRest) {
  OneEuroFilter f({.min_cutoff_hz = 1.0, .beta = 0.0, .d_cutoff_hz = 1.0});
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  double in2 = 0, out2 = 0;
  for (int i = 0; i < 600; ++i) {
    const double x = noise(rng);
    const double y = f.filter(x, kDt);
    if (i >= 30) in2 += x * x, out2 += y * y;
  }
  EXPECT_LT(std::sqrt(out2 / in2), 0.4);
}

// beta opens the cutoff with speed: on a fast ramp the lag shrinks.
TEST(OneEuro, BetaCutsTheLagOfAFastMove) {
  auto lag_at_end = [](double beta) {
    OneEuroFilter f({.min_cutoff_hz = 1.0, .beta = beta, .d_cutoff_hz = 1.0});
    double x = 0, y = 0;
    for (int i = 0; i < 30; ++i) {
      x = 60.0 * i * kDt;  // 60 units/s
      y = f.filter(x, kDt);
    }
    return x - y;
  };
  const double slow = lag_at_end(0.0), fast = lag_at_end(1.0);
  EXPECT_GT(slow, 5.0);
  EXPECT_LT(fast, 0.25 * slow);
}

TEST(OneEuro, ResetForgetsThePast) {
  OneEuroFilter f({.min_cutoff_hz = 0.5, .beta = 0.0, .d_cutoff_hz = 1.0});
  f.filter(0.0, kDt);
  f.filter(0.0, kDt);
  f.reset();
  EXPECT_DOUBLE_EQ(f.filter(10.0, kDt), 10.0);
}

}  // namespace
}  // namespace toonface
