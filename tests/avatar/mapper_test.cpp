// The mapper: interpolation between samples, calibration, channel curves,
// idle blinking and breathing, easing on loss.
#include "avatar/mapper.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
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

TEST(Mapper, CalibrationRemovesTheRestingPoseAndKeepsTheExpression) {
  MapperSettings s = plain();
  s.calibrate_s = 1.0;
  Mapper mapper(s);
  Performance p = face(8, 0);
  p.pitch_deg = -5;
  p.smile_pct = 20;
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
  // The smile is absolute; eyes, brows and mouth come relative to the user
  // already (the tracker's baselines), so nothing is subtracted from them.
  EXPECT_NEAR(r.smile, 0.2, 1e-6);
  EXPECT_NEAR(r.mouth_open, 0.1, 1e-6);
  EXPECT_NEAR(r.eye_open_left, 0.8, 1e-6);
  p.yaw_deg = 18;
  p.sample = 101;
  r = mapper.update(p, kTick);
  EXPECT_NEAR(r.yaw_deg, 10, 1e-6);
  mapper.recalibrate();
  EXPECT_FALSE(mapper.calibrated());
}

// Someone who grins from the first frame on: the calibration must not take
// the grin for his neutral face.
TEST(Mapper, AGrinFromTheStartIsNotCalibratedAway) {
  MapperSettings s = plain();
  s.calibrate_s = 2.0;
  Mapper mapper(s);
  Performance p = face(0, 0);
  p.smile_pct = 97;
  p.mouth_open = 0.4;
  p.brow_left = p.brow_right = 0.6;
  RigParams r;
  for (int tick = 0; tick < 120; ++tick) {
    p.sample = tick;
    r = mapper.update(p, kTick);
  }
  ASSERT_TRUE(mapper.calibrated());
  EXPECT_NEAR(r.smile, 0.97, 1e-6);
  EXPECT_NEAR(r.mouth_open, 0.4, 1e-6);
  EXPECT_NEAR(r.brow_left, 0.6, 1e-6);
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

TEST(Mapper, EveryChannelTakesItsOwnMap) {
  MapperSettings s = plain();
  s.pitch = {.gain = 1, .dead_zone = 0, .curve = 0.5};  // exaggerates small motions
  s.roll = {.gain = 1, .dead_zone = 5, .curve = 1, .min = -3, .max = 3};
  s.smile = {.gain = 3, .dead_zone = 0.1};
  s.eye_open = {.gain = 2};  // closes sooner
  s.brow = {.gain = 1, .dead_zone = 0, .curve = 1, .min = -1, .max = 0.4};
  Mapper mapper(s);
  Performance p = face(0, 1);
  p.pitch_deg = 7.5;       // 30 * (7.5 / 30)^0.5 = 15
  p.roll_deg = -20;        // (20 - 5) clamped to -3
  p.smile_pct = 30;        // (0.3 - 0.1) * 3
  p.eye_open_left = 0.8;   // closing 0.2 * 2 -> open 0.6
  p.eye_open_right = 0.4;  // closing 0.6 * 2 -> shut
  p.brow_left = 0.9;       // clamped to 0.4
  const RigParams r = mapper.update(p, kTick);
  EXPECT_NEAR(r.pitch_deg, 15, 1e-9);
  EXPECT_NEAR(r.roll_deg, -3, 1e-9);
  EXPECT_NEAR(r.smile, 0.6, 1e-9);
  EXPECT_NEAR(r.eye_open_left, 0.6, 1e-9);
  EXPECT_NEAR(r.eye_open_right, 0, 1e-9);
  EXPECT_NEAR(r.brow_left, 0.4, 1e-9);
  EXPECT_NEAR(r.brow_right, 0, 1e-9);
}

MapperSettings smoothed(double min_cutoff_hz, double beta) {
  MapperSettings s = plain();
  s.expression_filter = {.min_cutoff_hz = min_cutoff_hz, .beta = beta, .d_cutoff_hz = 1};
  return s;
}

// How much the shown value moves from one tick to the next (RMS): the
// jitter a viewer sees.
double jitter(const std::vector<double>& v) {
  double sum = 0;
  for (std::size_t i = 1; i < v.size(); ++i) sum += (v[i] - v[i - 1]) * (v[i] - v[i - 1]);
  return std::sqrt(sum / static_cast<double>(v.size() - 1));
}

// A still face whose expression measures jitter (sigma 3 smile points, 0.03
// mouth), sampled at 30 fps; returns {smile, mouth} as shown after the
// first second.
std::pair<std::vector<double>, std::vector<double>> still_noisy_face(const MapperSettings& s) {
  Mapper mapper(s);
  std::mt19937 random(7);
  std::normal_distribution<double> noise(0, 1);
  std::vector<double> smile, mouth;
  for (int tick = 0; tick < 300; ++tick) {
    Performance p = face(10 + noise(random), tick);
    p.smile_pct = 40 + 3 * noise(random);
    p.mouth_open = 0.3 + 0.03 * noise(random);
    const RigParams r = mapper.update(p, kTick);
    EXPECT_NEAR(r.yaw_deg, p.yaw_deg, 1e-9);  // pose is the tracker's to smooth
    if (tick < 30) continue;
    smile.push_back(r.smile);
    mouth.push_back(r.mouth_open);
  }
  return {smile, mouth};
}

TEST(Mapper, OneEuroSmoothingReducesExpressionJitterOnAStillFace) {
  const auto [raw_smile, raw_mouth] = still_noisy_face(smoothed(0, 0));  // 0: off
  const auto [smile, mouth] = still_noisy_face(smoothed(1.0, 3.0));
  // Off, the rig shows the measures' own jitter (sigma * sqrt(2)).
  EXPECT_NEAR(jitter(raw_smile), 0.03 * std::sqrt(2.0), 0.005);
  EXPECT_NEAR(jitter(raw_mouth), 0.03 * std::sqrt(2.0), 0.005);
  EXPECT_LT(jitter(smile), 0.4 * jitter(raw_smile)) << jitter(smile) << " vs " << jitter(raw_smile);
  EXPECT_LT(jitter(mouth), 0.4 * jitter(raw_mouth)) << jitter(mouth) << " vs " << jitter(raw_mouth);
  // ...and stays on the face's value: smoothing is not a bias.
  double mean = 0;
  for (double m : mouth) mean += m / static_cast<double>(mouth.size());
  EXPECT_NEAR(mean, 0.3, 0.01);
}

// Eyes open for a second, shut for `closed_ticks` samples, open again;
// returns the eye openness shown at each tick from the closing on.
std::vector<double> blink_through(const MapperSettings& s, int closed_ticks) {
  Mapper mapper(s);
  std::vector<double> shown;
  for (int tick = 0; tick < 30 + closed_ticks + 10; ++tick) {
    Performance p = face(0, tick);
    const bool shut = tick >= 30 && tick < 30 + closed_ticks;
    p.eye_open_left = p.eye_open_right = shut ? 0.0 : 1.0;
    const RigParams r = mapper.update(p, kTick);
    if (tick >= 30) shown.push_back(r.eye_open_left);
  }
  return shown;
}

TEST(Mapper, ABlinkStillClosesTheEyesThroughTheSmoothing) {
  // A 100 ms blink: three samples at 30 fps.
  const auto with_beta = blink_through(smoothed(1.0, 3.0), 3);
  EXPECT_LT(with_beta[0], 0.3) << "first closed sample";
  EXPECT_LT(*std::min_element(with_beta.begin(), with_beta.begin() + 3), 0.05);
  EXPECT_GT(with_beta.back(), 0.9);  // and the eyes open again
  // The speed term is what lets it through: without beta the same filter
  // swallows the blink.
  const auto without_beta = blink_through(smoothed(1.0, 0.0), 3);
  EXPECT_GT(*std::min_element(without_beta.begin(), without_beta.begin() + 3), 0.4);
}

TEST(Mapper, AFastStepPassesWithinAFewFrames) {
  Mapper mapper(smoothed(1.0, 3.0));
  Performance p = face(0, 0);
  for (int tick = 0; tick < 30; ++tick) {
    p.sample = tick;
    EXPECT_NEAR(mapper.update(p, kTick).mouth_open, 0, 1e-9);
  }
  std::vector<double> shown;
  p.mouth_open = 1.0;
  for (int tick = 30; tick < 36; ++tick) {
    p.sample = tick;
    shown.push_back(mapper.update(p, kTick).mouth_open);
  }
  EXPECT_GT(shown[0], 0.5);
  EXPECT_GT(shown[2], 0.95);
  for (std::size_t i = 1; i < shown.size(); ++i) EXPECT_GE(shown[i], shown[i - 1] - 1e-12);
}

TEST(Mapper, ChangedSmoothingSettingsApplyLive) {
  Mapper mapper(smoothed(0, 0));
  Performance p = face(0, 0);
  mapper.update(p, kTick);
  mapper.set_settings(smoothed(0.5, 0));  // a heavy filter: a step is slowed
  p.sample = 1;
  mapper.update(p, kTick);
  p.sample = 2;
  p.mouth_open = 1;
  EXPECT_LT(mapper.update(p, kTick).mouth_open, 0.5);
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
