// The mapper: interpolation between samples, calibration, channel curves,
// idle blinking and breathing, easing on loss.
#include "avatar/mapper.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace toonface::avatar {
namespace {

constexpr double kTick = 1.0 / 30;

MapperSettings plain() {
  MapperSettings s;
  s.follow_s = 0;
  s.found_ease_s = 0;
  s.auto_blink = false;
  s.breath_period_s = 0;
  return s;
}

Performance face(double yaw, std::uint64_t sample) {
  Performance p;
  p.tracked = true;
  p.sample = sample;
  p.yaw_deg = yaw;
  return p;
}

TEST(Mapper, A15FpsCameraGivesSmooth30FpsMotion) {
  Mapper mapper(plain());
  std::vector<double> yaw;
  for (int tick = 0; tick < 40; ++tick) {
    const std::uint64_t frame = tick / 2;  // a new camera frame every other tick
    yaw.push_back(mapper.update(face(2.0 * frame, frame), kTick).yaw_deg);
  }
  // After the first samples, every output tick moves by half a camera step:
  // no tick repeats the previous value (that would be a 15 fps stutter).
  for (int tick = 4; tick < 40; ++tick)
    EXPECT_NEAR(yaw[tick] - yaw[tick - 1], 1.0, 1e-9) << "tick " << tick;
}

TEST(Mapper, SameRateInputShowsEachSampleAtOnce) {
  Mapper mapper(plain());
  for (int tick = 0; tick < 10; ++tick) {
    const double yaw = mapper.update(face(3.0 * tick, tick), kTick).yaw_deg;
    EXPECT_NEAR(yaw, 3.0 * tick, 1e-9);
  }
}

TEST(Mapper, NeutralCalibrationRemovesTheRestingFace) {
  MapperSettings s = plain();
  s.calibrate_s = 1.0;
  Mapper mapper(s);
  Performance p = face(8, 0);
  p.pitch_deg = -5;
  p.smile = 20;
  p.mouth_open = 0.1;
  p.eye_open_left = p.eye_open_right = 0.8;
  for (int tick = 0; tick < 31; ++tick) {
    p.sample = tick;
    mapper.update(p, kTick);
  }
  ASSERT_TRUE(mapper.calibrated());
  p.sample = 100;
  RigParams r = mapper.update(p, kTick);
  EXPECT_NEAR(r.yaw_deg, 0, 1e-6);
  EXPECT_NEAR(r.pitch_deg, 0, 1e-6);
  EXPECT_NEAR(r.smile, 0, 1e-6);
  EXPECT_NEAR(r.mouth_open, 0, 1e-6);
  EXPECT_NEAR(r.eye_open_left, 1, 1e-6);  // a squinter's neutral reads as open
  p.yaw_deg = 18;
  p.sample = 101;
  r = mapper.update(p, kTick);
  EXPECT_NEAR(r.yaw_deg, 10, 1e-6);
  mapper.recalibrate();
  EXPECT_FALSE(mapper.calibrated());
}

TEST(Mapper, ChannelDeadZoneGainCurveAndClamp) {
  MapperSettings s = plain();
  s.yaw = {.gain = 2, .dead_zone = 2, .curve = 1, .min = -15, .max = 15};
  s.mouth_open = {.gain = 1, .dead_zone = 0, .curve = 2};
  Mapper mapper(s);
  EXPECT_NEAR(mapper.update(face(5, 1), kTick).yaw_deg, 6, 1e-9);      // (5 - 2) * 2
  EXPECT_NEAR(mapper.update(face(-1.5, 2), kTick).yaw_deg, 0, 1e-9);   // in the dead zone
  EXPECT_NEAR(mapper.update(face(-30, 3), kTick).yaw_deg, -15, 1e-9);  // clamped
  Performance p = face(0, 4);
  p.mouth_open = 0.5;
  EXPECT_NEAR(mapper.update(p, kTick).mouth_open, 0.25, 1e-9);  // curve 2
}

int blinks_in(Mapper& mapper, Performance p, double seconds) {
  int blinks = 0;
  bool closed = false;
  for (int tick = 0; tick < seconds / kTick; ++tick) {
    p.sample = tick;
    const double open = mapper.update(p, kTick).eye_open_left;
    if (open < 0.2 && !closed) ++blinks;
    closed = open < 0.2;
  }
  return blinks;
}

TEST(Mapper, BlinksByItselfOnlyWhenTheEyesAreNotTrusted) {
  MapperSettings s = plain();
  s.auto_blink = true;
  Performance glasses = face(0, 0);
  glasses.eyes_trusted = false;
  glasses.eye_open_left = glasses.eye_open_right = 0.1;  // unreliable: ignored
  Mapper a(s);
  const int untrusted = blinks_in(a, glasses, 20);
  EXPECT_GE(untrusted, 3);
  EXPECT_LE(untrusted, 10);
  Mapper b(s);
  EXPECT_EQ(blinks_in(b, face(0, 0), 20), 0);  // trusted, open eyes: no extra blinks
  Mapper c(s);
  Performance lost;
  EXPECT_GE(blinks_in(c, lost, 20), 3);  // the idle avatar blinks too
}

TEST(Mapper, Breathes) {
  MapperSettings s = plain();
  s.breath_period_s = 4;
  Mapper mapper(s);
  double low = 1, high = 0;
  for (int tick = 0; tick < 4 / kTick; ++tick) {
    const double b = mapper.update(face(0, tick), kTick).breath;
    low = std::min(low, b);
    high = std::max(high, b);
  }
  EXPECT_LT(low, 0.05);
  EXPECT_GT(high, 0.95);
}

TEST(Mapper, EasesToNeutralWhenLost) {
  MapperSettings s = plain();
  s.lost_ease_s = 0.5;
  Mapper mapper(s);
  mapper.update(face(20, 1), kTick);
  Performance lost;
  double previous = 20;
  for (int tick = 0; tick < 15; ++tick) {
    const double yaw = mapper.update(lost, kTick).yaw_deg;
    EXPECT_LE(yaw, previous + 1e-9);
    previous = yaw;
  }
  EXPECT_NEAR(previous, 0, 1e-9);
}

}  // namespace
}  // namespace toonface::avatar
