// Tracking a real webcam clip, compared with the CLM-framework reference.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <vector>

#include "tests/support/data_dir.hpp"
#include "tests/tracker/tracker_fixture.hpp"
#include "tracker/pose_reference.hpp"

namespace toonface::tracker {
namespace {

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const double ma = std::accumulate(a.begin(), a.end(), 0.0) / a.size();
  const double mb = std::accumulate(b.begin(), b.end(), 0.0) / b.size();
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

std::vector<FaceState> track_clip(const std::string& path) {
  auto tracker = testing::make_tracker();
  std::vector<FaceState> states;
  if (!tracker) return states;
  cv::VideoCapture capture(path);
  EXPECT_TRUE(capture.isOpened()) << path;
  cv::Mat frame, gray;
  for (std::uint64_t n = 0; capture.read(frame); ++n) {
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
    states.push_back(tracker->track(gray, static_cast<std::int64_t>(n) * 66'667, n));
  }
  return states;
}

TEST(VideoTracking, TracksVideo14AndItsYawFollowsTheClmReference) {
  TOONFACE_REQUIRE_DATA(video, "video/webcam/video14.wmv");
  TOONFACE_REQUIRE_DATA(pose_ref, "video/webcam/clm_reference/video14_pose.txt");
  TOONFACE_REQUIRE_DATA(fp_ref, "video/webcam/clm_reference/video14_fp.txt");

  const std::vector<FaceState> states = track_clip(video);
  ASSERT_EQ(states.size(), 171u);
  int tracked = 0;
  for (size_t i = 0; i < states.size(); ++i) {
    EXPECT_EQ(states[i].frame_sequence, i);
    tracked += states[i].tracked ? 1 : 0;
  }
  std::printf("video14: tracked %d of %zu frames\n", tracked, states.size());
  EXPECT_GE(tracked, static_cast<int>(std::ceil(0.95 * states.size())));

  // The reference is another tracker's output: its own failure flag
  // (`success` in _fp.txt) is 0 on 13 frames where its pose is stale, and the
  // frame after a failure is its re-initialisation; those frames are skipped.
  std::set<size_t> reference_unreliable;
  {
    std::ifstream in(fp_ref);
    std::string line;
    for (size_t i = 0; std::getline(in, line); ++i) {
      std::istringstream fields(line);
      int frame = 0, success = 1;
      fields >> frame >> success;
      if (success == 0) {
        for (size_t j = (i == 0 ? 0 : i - 1); j <= i + 1; ++j) reference_unreliable.insert(j);
      }
    }
  }
  // CLM's Ry (radians) has our sign: both grow when the face turns toward
  // the image's left (checked on video14, default and change_lighting,
  // where the correlation is positive at 0.7-0.9).
  std::vector<double> ours, reference;
  std::ifstream in(pose_ref);
  std::string line;
  for (size_t i = 0; std::getline(in, line) && i < states.size(); ++i) {
    std::istringstream fields(line);
    double frame, ms, one, tx, ty, tz, rx, ry, rz;
    ASSERT_TRUE(fields >> frame >> ms >> one >> tx >> ty >> tz >> rx >> ry >> rz) << line;
    if (!states[i].tracked || reference_unreliable.count(i) != 0) continue;
    ours.push_back(states[i].face.pose.yaw_deg);
    reference.push_back(ry * 180.0 / M_PI);
  }
  ASSERT_GE(ours.size(), 140u);
  const double r = pearson(ours, reference);
  std::printf("video14: yaw vs CLM Ry over %zu frames: r = %.3f\n", ours.size(), r);
  EXPECT_GE(r, 0.8);

  // The default estimator against the reference on every axis (issue 14):
  // the slopes and errors of `toonface eval -m 10` on video14 with a margin.
  // CLM's pitch zero sits ~5 deg from ours and its pitch follows ours at
  // r ~0.6 here, hence the looser pitch bounds (docs/pose.md).
  auto track = load_clm_track(pose_ref, fp_ref);
  ASSERT_TRUE(track.ok()) << track.error().message;
  std::vector<std::optional<Landmarks>> shapes;
  for (const auto& s : states)
    shapes.push_back(s.tracked ? std::optional(s.face.landmarks) : std::nullopt);
  const std::vector<bool> trusted = trusted_clm_frames(*track, shapes, {640, 480});
  std::vector<HeadPose> estimated, clm;
  for (size_t i = 0; i < states.size(); ++i) {
    if (!trusted[i]) continue;
    estimated.push_back(states[i].face.pose);
    clm.push_back((*track)[i].view_relative);
  }
  ASSERT_GE(estimated.size(), 140u);
  const PoseAgreement a = pose_agreement(estimated, clm);
  std::printf("video14 vs CLM (%d frames): MAE %.2f %.2f %.2f deg, slope %.2f %.2f %.2f\n",
              a.yaw.frames, a.yaw.mae_deg, a.pitch.mae_deg, a.roll.mae_deg, a.yaw.slope,
              a.pitch.slope, a.roll.slope);
  EXPECT_LT(a.yaw.mae_deg, 3.5);
  EXPECT_NEAR(a.yaw.slope, 1.0, 0.3);
  EXPECT_LT(a.roll.mae_deg, 3.0);
  EXPECT_NEAR(a.roll.slope, 1.0, 0.15);
  EXPECT_LT(a.pitch.mae_deg, 7.5);
  EXPECT_GT(a.pitch.slope, 0.35);
}

}  // namespace
}  // namespace toonface::tracker
