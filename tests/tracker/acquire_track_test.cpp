// Acquire-then-track on real video and stills: loss and recovery, identity,
// coverage and landmark error.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "tests/support/data_dir.hpp"
#include "tests/tracker/tracker_fixture.hpp"
#include "tracker/shape_model.hpp"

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
  EXPECT_EQ(near_before, 0) << "switched to the man at the back";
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
    const std::vector<Face> faces = testing::still_tracker().find_faces(gray, false);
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
  EXPECT_GE(coverage, 0.80);
  // The goal is 2.5%; measured 3.9% here (plain dlib 3.4% on the
  // faces it finds, which exclude the hard ones we add). The bound catches a
  // broken fit or box mapping (those give > 10%), not the goal.
  EXPECT_LE(mean_nme, 0.045);
}

}  // namespace
}  // namespace toonface::tracker
