// Tight face crops taken as the face (StillFraming::kCropIsTheFace, issue
// 14): AFW faces cut at their outermost annotated points.
#include "tracker/tight_crops.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "tests/support/data_dir.hpp"
#include "tests/tracker/tracker_fixture.hpp"
#include "tracker/fit_check.hpp"
#include "tracker/shape_model.hpp"

namespace toonface::tracker {
namespace {

namespace fs = std::filesystem;

double nme(const Landmarks& fit, const Landmarks& truth) {
  double e = 0;
  for (int i = 0; i < kLandmarkCount; ++i) e += cv::norm(fit.points_px[i] - truth.points_px[i]);
  return e / kLandmarkCount / cv::norm(truth.points_px[36] - truth.points_px[45]);
}

double mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TEST(TightCrop, TheAnnotationTouchesTheCropAtMarginOne) {
  TOONFACE_REQUIRE_DATA(pts, "landmarks/afw/1051618982_1.pts");
  const cv::Mat gray =
      cv::imread(fs::path(pts).replace_extension(".jpg").string(), cv::IMREAD_GRAYSCALE);
  const Result<Landmarks> truth = read_pts(pts);
  ASSERT_TRUE(truth.ok());
  const TightCrop crop = make_tight_crop(gray, *truth, 1.0);
  ASSERT_EQ(crop.gray.size(), cv::Size(256, 256));
  const cv::Rect2d b = landmark_bounds(crop.truth);
  // The larger side spans the crop, the other is centred in it.
  EXPECT_NEAR(std::max(b.width, b.height), 256.0, 4.0);
  EXPECT_NEAR(b.x + b.width / 2, 127.5, 2.0);
  EXPECT_NEAR(b.y + b.height / 2, 127.5, 2.0);
}

// Every 8th AFW face, cut tight (64 px, enlarged): fitted as the face with
// the box searched, they come out about as well as where a detector finds
// them, and far better than in GENKI's framing (what --assume-face did).
TEST(TightCrop, SearchedBoxFitsTightCropsAsWellAsDetectedFaces) {
  TOONFACE_REQUIRE_DATA(dir, "landmarks/afw");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".pts") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<double> searched, framed, detected, searched_on_detected;
  for (size_t i = 0; i < files.size(); i += 8) {
    const cv::Mat gray =
        cv::imread(fs::path(files[i]).replace_extension(".jpg").string(), cv::IMREAD_GRAYSCALE);
    const Result<Landmarks> truth = read_pts(files[i].string());
    ASSERT_TRUE(truth.ok() && !gray.empty()) << files[i];
    const TightCrop crop = make_tight_crop(gray, *truth, 1.0);
    FaceTracker& t = testing::still_tracker();
    const std::vector<Face> as_face = t.find_faces(crop.gray, StillFraming::kCropIsTheFace);
    ASSERT_EQ(as_face.size(), 1u);
    searched.push_back(nme(as_face[0].landmarks, crop.truth));
    framed.push_back(
        nme(t.find_faces(crop.gray, StillFraming::kGenkiCrop).front().landmarks, crop.truth));
    const std::vector<Face> found = t.find_faces(crop.gray, StillFraming::kFindFaces);
    if (!found.empty() && nme(found[0].landmarks, crop.truth) < 0.5) {
      detected.push_back(nme(found[0].landmarks, crop.truth));
      searched_on_detected.push_back(searched.back());
    }
  }
  std::printf(
      "tight AFW crops: %zu, NME searched %.4f (median %.4f), framed %.4f; detected %zu: "
      "searched %.4f (median %.4f), detector %.4f (median %.4f)\n",
      searched.size(), mean(searched), median(searched), mean(framed), detected.size(),
      mean(searched_on_detected), median(searched_on_detected), mean(detected), median(detected));
  ASSERT_GE(searched.size(), 40u);
  ASSERT_GE(detected.size(), 25u);
  // eval -m 11 on all 341 AFW+Menpo faces: 6.6% searched, 32.1% framed;
  // on the detected ones 4.2% searched, 4.8% the detector's box.
  EXPECT_LT(mean(searched), 0.08);
  EXPECT_LT(mean(searched), mean(framed) / 3);
  // Medians: one face of this subset the search fits worse than the
  // detector moves the mean by a point (4.8% against 3.8%).
  EXPECT_LT(median(searched_on_detected), median(detected) + 0.005);
}

}  // namespace
}  // namespace toonface::tracker
