// Acquire-then-track on real video and stills: loss and recovery, identity,
// coverage and landmark error.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <sstream>

#include "tests/support/data_dir.hpp"
#include "tests/tracker/tracker_fixture.hpp"
#include "tracker/shape_model.hpp"
#include "tracker/track_measures.hpp"

namespace toonface::tracker {
namespace {

std::vector<cv::Mat> read_gray_frames(const std::string& path, double* fps) {
  cv::VideoCapture capture(path);
  EXPECT_TRUE(capture.isOpened()) << path;
  if (fps) *fps = capture.get(cv::CAP_PROP_FPS);
  std::vector<cv::Mat> frames;
  cv::Mat frame, gray;
  while (capture.read(frame)) {
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
    frames.push_back(gray.clone());
  }
  return frames;
}

std::vector<std::optional<Landmarks>> track_shapes(FaceTracker& tracker,
                                                   const std::vector<cv::Mat>& frames,
                                                   std::vector<double>* yaw_deg = nullptr) {
  std::vector<std::optional<Landmarks>> shapes;
  for (size_t i = 0; i < frames.size(); ++i) {
    const FaceState s = tracker.track(frames[i], static_cast<std::int64_t>(i) * 66'667, i);
    shapes.push_back(s.tracked ? std::optional(s.face.landmarks) : std::nullopt);
    if (yaw_deg) yaw_deg->push_back(s.tracked ? s.face.pose.yaw_deg : std::nan(""));
  }
  return shapes;
}

// Issue 3, measure 3: the One Euro filters in the shape model's parameter
// space at least halve the still-face jitter of the same fit without them
// (measured 0.36 of it; 0.35 of raw per-frame dlib's in `toonface eval`).
TEST(AcquireTrack, SmoothingHalvesTheJitterOfAStillFace) {
  TOONFACE_REQUIRE_DATA(video, "video/webcam/default.wmv");
  TOONFACE_REQUIRE_DATA(pose_ref, "video/webcam/clm_reference/default_pose.txt");
  const std::vector<cv::Mat> frames = read_gray_frames(video, nullptr);
  const Result<std::vector<bool>> found = still_frames(pose_ref, frames.size());
  ASSERT_TRUE(found.ok()) << found.error().message;
  const std::vector<bool>& still = found.value();
  ASSERT_GT(std::count(still.begin(), still.end(), true), 50);
  auto smoothed = testing::make_tracker();
  auto raw = testing::make_tracker({.smoothing = false});
  ASSERT_TRUE(smoothed && raw);
  const double with = still_face_jitter(track_shapes(*smoothed, frames), still);
  const double without = still_face_jitter(track_shapes(*raw, frames), still);
  std::printf("still-face jitter: %.4f smoothed, %.4f unsmoothed (ratio %.2f)\n", with, without,
              with / without);
  ASSERT_GT(without, 0);
  EXPECT_LE(with, 0.5 * without);
}

// Issue 3, measure 4: the smoothed yaw of video14 trails the unsmoothed one
// by at most a frame (the lag that maximises their cross-correlation).
TEST(AcquireTrack, SmoothedYawLagsTheRawYawByAtMostOneFrame) {
  TOONFACE_REQUIRE_DATA(video, "video/webcam/video14.wmv");
  const std::vector<cv::Mat> frames = read_gray_frames(video, nullptr);
  auto smoothed = testing::make_tracker();
  auto raw = testing::make_tracker({.smoothing = false});
  ASSERT_TRUE(smoothed && raw);
  std::vector<double> a, b;
  track_shapes(*smoothed, frames, &a);
  track_shapes(*raw, frames, &b);
  // The first frames wait for acquisition; the same in both runs.
  const int best_lag = trailing_frames(b, a);
  std::printf("smoothed yaw lag: %d frame(s)\n", best_lag);
  EXPECT_GE(best_lag, 0);
  EXPECT_LE(best_lag, 1);
}

// Per-user neutral pose: with neutral_pose_frames = N the median pose of the
// first N tracked frames is subtracted from every later one.
TEST(AcquireTrack, NeutralPoseOffsetIsTheMedianOfTheFirstFrames) {
  TOONFACE_REQUIRE_DATA(video, "video/webcam/default.wmv");
  std::vector<cv::Mat> frames = read_gray_frames(video, nullptr);
  frames.resize(60);
  constexpr int kNeutral = 15;
  auto plain = testing::make_tracker();
  auto neutral = testing::make_tracker({.neutral_pose_frames = kNeutral});
  ASSERT_TRUE(plain && neutral);
  std::vector<HeadPose> a, b;
  for (size_t i = 0; i < frames.size(); ++i) {
    const auto t = static_cast<std::int64_t>(i) * 66'667;
    const FaceState p = plain->track(frames[i], t, i), n = neutral->track(frames[i], t, i);
    ASSERT_EQ(p.tracked, n.tracked) << i;
    if (p.tracked) a.push_back(p.face.pose), b.push_back(n.face.pose);
  }
  ASSERT_GT(a.size(), 2u * kNeutral);
  auto median_of_first = [&](double HeadPose::*angle) {
    std::vector<double> v;
    for (int i = 0; i < kNeutral; ++i) v.push_back(a[i].*angle);
    std::nth_element(v.begin(), v.begin() + kNeutral / 2, v.end());
    return v[kNeutral / 2];
  };
  const double yaw0 = median_of_first(&HeadPose::yaw_deg);
  const double pitch0 = median_of_first(&HeadPose::pitch_deg);
  std::printf("neutral pose of the first %d frames: yaw %.2f, pitch %.2f deg\n", kNeutral, yaw0,
              pitch0);
  for (size_t i = kNeutral; i < a.size(); ++i) {
    EXPECT_NEAR(b[i].yaw_deg, a[i].yaw_deg - yaw0, 1e-6) << i;
    EXPECT_NEAR(b[i].pitch_deg, a[i].pitch_deg - pitch0, 1e-6) << i;
  }
}

TEST(AcquireTrack, BlackFramesLoseTheFaceAtOnceAndItIsFoundWithinHalfASecond) {
  TOONFACE_REQUIRE_DATA(video, "video/webcam/video14.wmv");
  double fps = 0;
  std::vector<cv::Mat> frames = read_gray_frames(video, &fps);
  ASSERT_EQ(frames.size(), 171u);
  ASSERT_NEAR(fps, 15, 0.5);
  const int cut = 80, black = 15;  // 1 s
  for (int i = cut; i < cut + black; ++i) frames[i] = cv::Mat::zeros(frames[i].size(), CV_8UC1);
  auto tracker = testing::make_tracker();
  ASSERT_TRUE(tracker);
  std::vector<FaceState> states;
  for (size_t i = 0; i < frames.size(); ++i)
    states.push_back(tracker->track(frames[i], static_cast<std::int64_t>(i) * 66'667, i));
  ASSERT_TRUE(states[cut - 1].tracked) << "tracked before the cut";
  EXPECT_GT(states[cut - 1].confidence, 0.5);
  int lost_after = -1, found_after = -1;
  for (int i = cut; i < static_cast<int>(states.size()) && lost_after < 0; ++i)
    if (!states[i].tracked) lost_after = i - cut;
  for (int i = cut + black; i < static_cast<int>(states.size()) && found_after < 0; ++i)
    if (states[i].tracked) found_after = i - cut - black;
  std::printf("lost %d frames after the cut, found %d frames after the return\n", lost_after,
              found_after);
  ASSERT_GE(lost_after, 0);
  EXPECT_LE(lost_after, 2);
  for (int i = cut + 2; i < cut + black; ++i) {
    EXPECT_FALSE(states[i].tracked) << "black frame " << i;
    EXPECT_EQ(states[i].confidence, 0.0);
  }
  ASSERT_GE(found_after, 0);
  EXPECT_LE(found_after, static_cast<int>(std::floor(0.5 * fps)));
}

// Three stills of video14 held 3 s each (frames 37, 1, 22; the face moves
// 110 px from the first to the second): a cut the flow cannot follow. The
// track must be on each new still's face within 1.5 s (the detector's check
// runs once a second), not stay where the face was.
TEST(AcquireTrack, AfterACutTheTrackMovesToTheFaceWithinASecondAndAHalf) {
  TOONFACE_REQUIRE_DATA(video, "video/webcam/video14.wmv");
  const std::vector<cv::Mat> frames = read_gray_frames(video, nullptr);
  ASSERT_GT(frames.size(), 40u);
  auto tracker = testing::make_tracker();
  ASSERT_TRUE(tracker);
  const auto centre = [](const Landmarks& l) {
    cv::Point2f c(0, 0);
    for (const auto& p : l.points_px) c += p;
    return c / static_cast<float>(kLandmarkCount);
  };
  constexpr int kHeld = 45, kSettled = 23;  // 3 s and 1.5 s at 15 fps
  std::uint64_t k = 0;
  for (const int still : {37, 1, 22}) {
    const std::vector<Face> truth =
        testing::still_tracker().find_faces(frames[still], StillFraming::kFindFaces);
    ASSERT_EQ(truth.size(), 1u) << "frame " << still;
    const cv::Point2f expected = centre(truth[0].landmarks);
    const double width = truth[0].box_px.width;
    int on_face = 0;
    for (int i = 0; i < kHeld; ++i, ++k) {
      const FaceState s = tracker->track(frames[still], static_cast<std::int64_t>(k) * 66'667, k);
      if (i >= kSettled && s.tracked && cv::norm(centre(s.face.landmarks) - expected) < 0.1 * width)
        ++on_face;
    }
    EXPECT_EQ(on_face, kHeld - kSettled) << "frame " << still << ": the track stayed off the face";
  }
}

// An interlaced camera at a cut gives one frame whose even rows show the old
// picture and odd rows the new one. On video14's frames 2 then 47 the fit on
// that frame stuck in a wrong shape on the right face (yaw -0.2, roll +11
// where a fresh fit gives +10.4, -16.7), which the shape model and the
// detector's "is the track on a face" check both accept; the check now
// re-fits in the detector's box and takes that fit when the two disagree.
TEST(AcquireTrack, AFieldMixedFrameAtACutDoesNotLeaveTheFitStuck) {
  TOONFACE_REQUIRE_DATA(video, "video/webcam/video14.wmv");
  const std::vector<cv::Mat> frames = read_gray_frames(video, nullptr);
  ASSERT_GT(frames.size(), 47u);
  // As the V4L2 test feeds them: 720x480, the size vivid's S-Video loop has.
  cv::Mat before, after;
  cv::resize(frames[1], before, cv::Size(720, 480));
  cv::resize(frames[46], after, cv::Size(720, 480));
  cv::Mat mixed = before.clone();
  for (int y = 1; y < mixed.rows; y += 2) after.row(y).copyTo(mixed.row(y));
  const std::vector<Face> truth =
      testing::still_tracker().find_faces(after, StillFraming::kFindFaces);
  ASSERT_EQ(truth.size(), 1u);
  const auto& t = truth[0].landmarks.points_px;
  const double eyes = cv::norm(t[36] - t[45]);
  auto tracker = testing::make_tracker();
  ASSERT_TRUE(tracker);
  std::uint64_t k = 0;
  auto track = [&](const cv::Mat& gray) {
    const FaceState s = tracker->track(gray, static_cast<std::int64_t>(k) * 200'000, k);
    ++k;
    return s;
  };
  for (int i = 0; i < 9; ++i) track(before);  // acquired on the second frame
  ASSERT_TRUE(track(before).tracked);
  track(mixed);
  constexpr int kHeld = 20, kSettled = 8;  // 4 s and 1.6 s at 5 fps
  int on_shape = 0;
  double worst = 0;
  for (int i = 0; i < kHeld; ++i) {
    const FaceState s = track(after);
    if (i < kSettled || !s.tracked) continue;
    double sum = 0;
    for (int p = 0; p < kLandmarkCount; ++p)
      sum +=
          cv::norm(s.face.landmarks.points_px[static_cast<size_t>(p)] - t[static_cast<size_t>(p)]);
    const double distance = sum / kLandmarkCount / eyes;
    worst = std::max(worst, distance);
    on_shape += distance < 0.05 ? 1 : 0;
  }
  EXPECT_EQ(on_shape, kHeld - kSettled)
      << "worst mean point distance " << worst << " of the eye-corner distance";
}

// multi_face.avi: a person close to the camera, two standing behind. The CLM
// reference follows the man at the back for frames 1-387 (data README), so
// our track, which must stay on the person in front, must be far from the
// reference's head position there and near it from frame 388 on.
TEST(AcquireTrack, KeepsThePersonInFrontOnMultiFace) {
  TOONFACE_REQUIRE_DATA(video, "video/webcam/multi_face.avi");
  TOONFACE_REQUIRE_DATA(pose_ref, "video/webcam/clm_reference/multi_face_pose.txt");
  std::vector<cv::Point2d> reference;  // the reference head position, projected (fx = fy = 500)
  {
    std::ifstream in(pose_ref);
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream f(line);
      double frame, ms, one, tx, ty, tz;
      if (f >> frame >> ms >> one >> tx >> ty >> tz)
        reference.emplace_back(500 * tx / tz + 320, 500 * ty / tz + 240);
    }
  }
  const std::vector<cv::Mat> frames = read_gray_frames(video, nullptr);
  ASSERT_GE(frames.size(), 700u);
  auto tracker = testing::make_tracker();
  ASSERT_TRUE(tracker);
  int tracked = 0, near_before = 0, far_before = 0, near_after = 0, far_after = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const FaceState s = tracker->track(frames[i], static_cast<std::int64_t>(i) * 33'333, i);
    if (!s.tracked || i >= reference.size()) continue;
    ++tracked;
    cv::Point2f c(0, 0);
    for (const auto& p : s.face.landmarks.points_px) c += p;
    c /= static_cast<float>(kLandmarkCount);
    const double d = cv::norm(cv::Point2d(c) - reference[i]);
    const bool near = d < 60;
    if (i < 387)
      (near ? near_before : far_before)++;
    else if (i > 400)
      (near ? near_after : far_after)++;
  }
  std::printf(
      "multi_face: tracked %d/%zu; before 388: %d near the man behind, %d away; after: %d near "
      "the person in front, %d away\n",
      tracked, frames.size(), near_before, far_before, near_after, far_after);
  EXPECT_GE(tracked, static_cast<int>(0.8 * frames.size()));
  // The man at the back (a 73 px face) is found while the person in front
  // looks down in the first frames; the first check, a second later, hands
  // the track to the nearer face, and it is never taken back.
  EXPECT_LE(near_before, 35) << "stayed on the man at the back";
  EXPECT_GE(far_before, 300);
  EXPECT_GE(near_after, static_cast<int>(0.9 * (near_after + far_after)));
}

struct StillResult {
  int images = 0, found = 0;
  double nme_sum = 0;
};

StillResult score_afw(int every) {
  StillResult r;
  const std::filesystem::path dir = testing::data_dir() / "landmarks" / "afw";
  std::vector<std::filesystem::path> pts;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".pts") pts.push_back(e.path());
  std::sort(pts.begin(), pts.end());
  for (size_t i = 0; i < pts.size(); i += static_cast<size_t>(every)) {
    auto truth = read_pts(pts[i].string());
    EXPECT_TRUE(truth.ok());
    std::filesystem::path image = pts[i];
    image.replace_extension(".jpg");
    const cv::Mat gray = cv::imread(image.string(), cv::IMREAD_GRAYSCALE);
    EXPECT_FALSE(gray.empty()) << image;
    ++r.images;
    cv::Point2f tc(0, 0);
    float x0 = 1e9f, x1 = -1e9f, y0 = 1e9f, y1 = -1e9f;
    for (const auto& p : truth->points_px) {
      tc += p;
      x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y),
      y1 = std::max(y1, p.y);
    }
    tc /= static_cast<float>(kLandmarkCount);
    double best = 0.2 * std::max(x1 - x0, y1 - y0);
    const Face* match = nullptr;
    const std::vector<Face> faces =
        testing::still_tracker().find_faces(gray, StillFraming::kFindFaces);
    for (const Face& f : faces) {
      cv::Point2f c(0, 0);
      for (const auto& p : f.landmarks.points_px) c += p;
      c /= static_cast<float>(kLandmarkCount);
      if (cv::norm(c - tc) < best) best = cv::norm(c - tc), match = &f;
    }
    if (!match) continue;
    ++r.found;
    double e = 0;
    for (int k = 0; k < kLandmarkCount; ++k)
      e += cv::norm(match->landmarks.points_px[k] - truth->points_px[k]);
    r.nme_sum += e / kLandmarkCount / cv::norm(truth->points_px[36] - truth->points_px[45]);
  }
  return r;
}

// Every 4th AFW face (85 of 337) keeps the test short; `toonface eval`
// reports all of them. Plain dlib finds 59% of the faces (issue 3).
TEST(AcquireTrack, FindsMostAfwFacesWithSmallLandmarkError) {
  TOONFACE_REQUIRE_DATA(afw, "landmarks/afw");
  const StillResult r = score_afw(4);
  ASSERT_EQ(r.images, 85);
  const double coverage = static_cast<double>(r.found) / r.images;
  const double mean_nme = r.nme_sum / std::max(1, r.found);
  std::printf("AFW every 4th: found %d/%d (%.1f%%), NME %.2f%%\n", r.found, r.images,
              100 * coverage, 100 * mean_nme);
  // Measured 82/85 (96.5%); the goal over all 337 is 95%.
  EXPECT_GE(coverage, 0.93);
  // The goal is 2.5%; measured 3.82% here (plain dlib 3.4% on the
  // faces it finds, which exclude the hard ones we add). The bound catches a
  // worse fit or box mapping, not the goal.
  EXPECT_LE(mean_nme, 0.041);
}

}  // namespace
}  // namespace toonface::tracker
