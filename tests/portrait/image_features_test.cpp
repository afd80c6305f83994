// Hair, beard and glasses told from the photo (portrait/image_features.hpp,
// portrait/drawing.hpp): on real AFW photos (../shared/data/landmarks/afw)
// and on the organ library's own drawings.
#include "portrait/image_features.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "portrait/colours.hpp"
#include "portrait/drawing.hpp"
#include "portrait/face_stats.hpp"
#include "portrait/match.hpp"
#include "portrait/organ_library.hpp"
#include "portrait/portrait.hpp"
#include "tests/portrait/shipped_models.hpp"
#include "tests/support/data_dir.hpp"
#include "tracker/shape_model.hpp"

namespace toonface::portrait {
namespace {

namespace fs = std::filesystem;

struct Photo {
  std::string path;
  cv::Mat bgr;
  FacePoints face;
};

// The frontal AFW faces with their photos, every `step`th.
std::vector<Photo> frontal_photos(int step = 1) {
  std::vector<Photo> out;
  const std::string dir = testing::data_path("landmarks/afw");
  if (dir.empty()) return out;
  std::vector<std::string> pts;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".pts") pts.push_back(e.path().string());
  std::sort(pts.begin(), pts.end());
  int k = 0;
  for (const std::string& p : pts) {
    auto l = tracker::read_pts(p);
    if (!l.ok()) continue;
    Photo photo;
    for (int i = 0; i < kFacePointCount; ++i)
      photo.face[i] = {l->points_px[i].x, l->points_px[i].y};
    if (why_not_portrait(photo.face)) continue;
    if (k++ % step != 0) continue;
    photo.path = fs::path(p).replace_extension(".jpg").string();
    photo.bgr = cv::imread(photo.path, cv::IMREAD_COLOR);
    if (!photo.bgr.empty()) out.push_back(std::move(photo));
  }
  return out;
}

std::map<std::string, std::string> chosen(const Photo& p) {
  const Portrait made = make_portrait(library(), stats(), p.face, p.bgr, p.face, {}, {}, "test");
  std::map<std::string, std::string> out;
  for (const OrganChoice& c : made.choices) out[c.organ_class] = c.variant;
  return out;
}

double feature(const std::string& organ_class, const std::string& variant, int i) {
  return library().of(organ_class).find(variant)->descriptor[static_cast<std::size_t>(i)];
}

std::optional<ImageFeatures> features_of(const cv::Mat& bgr, const FacePoints& face) {
  const auto colours = feature_colours(sample_colours(bgr, face));
  if (!colours) return std::nullopt;
  return measure_image_features(bgr, face, *colours);
}

cv::Point px(const Point& p) {
  return {static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))};
}

Point eye_centre(const FacePoints& f, int first) {
  Point c;
  for (int i = first; i < first + 6; ++i) c.x += f[i].x / 6, c.y += f[i].y / 6;
  return c;
}

double iod(const FacePoints& f) {
  const Point l = eye_centre(f, 36), r = eye_centre(f, 42);
  return std::hypot(r.x - l.x, r.y - l.y);
}

// The library's drawings are measured, not typed in: glasses have frames
// where a face's would be, a full beard is darker than stubble, a fringe
// covers the forehead, bald has no crown; and a variant drawn without its
// fringe measures as having none.
TEST(ImageFeatures, TheVariantsFeaturesComeFromTheirDrawings) {
  const auto& hair = image_feature_names(ImageClass::kHair);
  ASSERT_EQ(hair[0], "crown");
  ASSERT_EQ(hair[1], "fringe");
  ASSERT_EQ(hair[4], "below_jaw");
  EXPECT_GT(feature("hair", "bob_fringe", 1), 0.5);
  EXPECT_LT(feature("hair", "bob", 1), 0.1);
  EXPECT_LT(feature("hair", "bald", 0), 0.2);
  EXPECT_GT(feature("hair", "long_straight", 4), 0.8);
  EXPECT_LT(feature("hair", "bob", 4), 0.1);
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(feature("beard", "none", i), 0);
    EXPECT_GT(feature("beard", "full", i), feature("beard", "stubble", i));
  }
  EXPECT_GT(feature("beard", "goatee", 1), feature("beard", "moustache", 1) + 0.5);
  for (int i = 0; i < 2; ++i) EXPECT_GT(feature("glasses", "round", i), 0.05);

  // The same library with bob_fringe's fringe taken out of its drawing.
  std::ifstream in(models("organs.json"));
  nlohmann::json j = nlohmann::json::parse(in);
  for (auto& v : j["classes"]["hair"])
    if (v["name"] == "bob_fringe") {
      auto& parts = v["parts"];
      parts.erase(std::remove_if(parts.begin(), parts.end(),
                                 [](const nlohmann::json& p) { return p["name"] == "fringe"; }),
                  parts.end());
    }
  auto edited = parse_organ_library(j.dump(), "organs.json");
  ASSERT_TRUE(edited.ok()) << edited.error().message;
  EXPECT_LT(edited->of("hair").find("bob_fringe")->descriptor[1], 0.05);
}

// A photo resized or turned in its plane measures (nearly) the same.
TEST(ImageFeatures, DoNotChangeMuchWithTheFacesSizeOrRoll) {
  const auto photos = frontal_photos(9);
  ASSERT_GE(photos.size(), 10u) << "landmarks/afw photos missing (TOONFACE_DATA)";
  int compared = 0, features = 0, beyond = 0;
  double worst = 0;
  for (const Photo& p : photos) {
    const auto before = features_of(p.bgr, p.face);
    if (!before) continue;
    const cv::Point2f centre(static_cast<float>(p.bgr.cols) / 2,
                             static_cast<float>(p.bgr.rows) / 2);
    const cv::Mat m = cv::getRotationMatrix2D(centre, 8, 0.6);  // 8 degrees, 60% size
    cv::Mat moved;
    cv::warpAffine(p.bgr, moved, m, p.bgr.size(), cv::INTER_AREA, cv::BORDER_REPLICATE);
    FacePoints f;
    for (int i = 0; i < kFacePointCount; ++i)
      f[i] = {
          m.at<double>(0, 0) * p.face[i].x + m.at<double>(0, 1) * p.face[i].y + m.at<double>(0, 2),
          m.at<double>(1, 0) * p.face[i].x + m.at<double>(1, 1) * p.face[i].y + m.at<double>(1, 2)};
    const auto after = features_of(moved, f);
    ASSERT_TRUE(after.has_value()) << p.path;
    for (ImageClass c : kImageClasses)
      for (std::size_t i = 0; i < before->of(c).size(); ++i) {
        const double x = before->of(c)[i], y = after->of(c)[i];
        if (!std::isfinite(x) || !std::isfinite(y)) continue;
        // The regions' own scale: hair and glasses fractions 0..1, beard
        // darkness about 0..1.
        worst = std::max(worst, std::abs(x - y));
        ++features;
        if (std::abs(x - y) > 0.2) {
          ++beyond;
          std::printf("[ figures  ] %s: %s.%s %.3f -> %.3f\n", p.path.c_str(),
                      std::string(image_class_name(c)).c_str(),
                      std::string(image_feature_names(c)[i]).c_str(), x, y);
        }
      }
    ++compared;
  }
  std::printf(
      "[ figures  ] %d photos at 60%% and turned 8 deg: %d of %d features changed by more than "
      "0.2, worst %.3f\n",
      compared, beyond, features, worst);
  EXPECT_GE(compared, 10);
  // (A few do: the sampled hair colour moves a little, and with it which
  // pixels at a region's edge count as hair.)
  EXPECT_LE(beyond * 20, features);
}

// Measure 3 of issue 16 for the image: glasses drawn on a face are seen, a
// dark beard painted on the jaw is a beard (and the landmark classes stay as
// they were), the hair darkened makes the hair colour darker and the skin
// stays, the skin shifted toward red makes the skin colour redder.
TEST(ImageMatch, TheMatchFollowsWhatIsPaintedOnThePhoto) {
  const auto photos = frontal_photos(3);
  ASSERT_GE(photos.size(), 30u) << "landmarks/afw photos missing (TOONFACE_DATA)";
  int skin_tried = 0, redder = 0;
  int glasses_tried = 0, glasses_seen = 0, beard_tried = 0, beard_seen = 0, darker = 0,
      hair_tried = 0;
  for (const Photo& p : photos) {
    const auto before = chosen(p);
    const Portrait made = make_portrait(library(), stats(), p.face, p.bgr, p.face, {}, {}, "t");
    const double d = iod(p.face);
    if (before.at("glasses") == "none" && d >= 30) {
      // Round dark frames about each eye, and a bridge between them.
      cv::Mat painted = p.bgr.clone();
      const Point l = eye_centre(p.face, 36), r = eye_centre(p.face, 42);
      const int radius = static_cast<int>(std::lround(0.3 * d));
      const int width = std::max(2, static_cast<int>(std::lround(0.05 * d)));
      cv::circle(painted, px(l), radius, cv::Scalar(30, 30, 30), width, cv::LINE_AA);
      cv::circle(painted, px(r), radius, cv::Scalar(30, 30, 30), width, cv::LINE_AA);
      cv::line(painted, px({l.x + radius, l.y}), px({r.x - radius, r.y}), cv::Scalar(30, 30, 30),
               width, cv::LINE_AA);
      const auto after = chosen({p.path, painted, p.face});
      ++glasses_tried;
      glasses_seen += after.at("glasses") != "none";
      for (const char* organ : {"face", "eyes", "brows", "nose", "mouth"})
        EXPECT_EQ(after.at(organ), before.at(organ)) << p.path;
    }
    if (before.at("beard") == "none" && made.sampled.sampled.contains("hair")) {
      // The hair's colour over the chin and the jaw below the mouth.
      cv::Mat painted = p.bgr.clone();
      std::vector<cv::Point> beard;
      for (int i = 3; i <= 13; ++i) beard.push_back(px(p.face[i]));
      for (int i : {54, 55, 56, 57, 58, 59, 48}) beard.push_back(px(p.face[i]));
      const std::string hex = made.sampled.sampled.at("hair").hex;
      const long v = std::strtol(hex.c_str() + 1, nullptr, 16);
      cv::fillPoly(painted, std::vector<std::vector<cv::Point>>{beard},
                   cv::Scalar(v & 255, (v >> 8) & 255, (v >> 16) & 255), cv::LINE_AA);
      const auto after = chosen({p.path, painted, p.face});
      ++beard_tried;
      beard_seen += after.at("beard") == "goatee" || after.at("beard") == "full";
      for (const char* organ : {"face", "eyes", "brows", "nose", "mouth"})
        EXPECT_EQ(after.at(organ), before.at(organ)) << p.path;
    }
    if (made.sampled.sampled.contains("skin")) {
      // The face (inside its jaw line and brows) shifted toward red: the
      // sampled skin is redder.
      cv::Mat lab, painted, inside = cv::Mat::zeros(p.bgr.size(), CV_8UC1);
      std::vector<cv::Point> outline;
      for (int i = 0; i <= 16; ++i) outline.push_back(px(p.face[i]));
      for (int i = 26; i >= 17; --i) outline.push_back(px(p.face[i]));
      cv::fillPoly(inside, std::vector<std::vector<cv::Point>>{outline}, cv::Scalar(255));
      p.bgr.convertTo(painted, CV_32FC3, 1.0 / 255);
      cv::cvtColor(painted, lab, cv::COLOR_BGR2Lab);
      for (int y = 0; y < lab.rows; ++y)
        for (int x = 0; x < lab.cols; ++x)
          if (inside.at<std::uint8_t>(y, x)) lab.at<cv::Vec3f>(y, x)[1] += 8;
      cv::cvtColor(lab, painted, cv::COLOR_Lab2BGR);
      painted.convertTo(painted, CV_8UC3, 255);
      const Portrait again =
          make_portrait(library(), stats(), p.face, painted, p.face, {}, {}, "t");
      ++skin_tried;
      redder += again.sampled.sampled.contains("skin") &&
                again.sampled.sampled.at("skin").lab.a > made.sampled.sampled.at("skin").lab.a + 4;
    }
    if (made.sampled.sampled.contains("hair")) {
      // The top of the head (0.8 to 1.6 IOD above the brows) darkened: the
      // sampled hair is darker, the skin (the cheeks) stays.
      cv::Mat lab, painted;
      p.bgr.convertTo(painted, CV_32FC3, 1.0 / 255);
      cv::cvtColor(painted, lab, cv::COLOR_BGR2Lab);
      const Lab hair = made.sampled.sampled.at("hair").lab;
      const Point l = eye_centre(p.face, 36), r = eye_centre(p.face, 42);
      const Point mid{(l.x + r.x) / 2, (l.y + r.y) / 2};
      const Point up{(r.y - l.y) / d, -(r.x - l.x) / d};
      double brows = 0;
      for (int i = 17; i <= 26; ++i)
        brows += ((p.face[i].x - mid.x) * up.x + (p.face[i].y - mid.y) * up.y) / 10;
      for (int y = 0; y < lab.rows; ++y)
        for (int x = 0; x < lab.cols; ++x)
          if (const double above = (x - mid.x) * up.x + (y - mid.y) * up.y;
              above > brows + 0.8 * d && above < brows + 1.6 * d &&
              std::abs((x - mid.x) * up.y - (y - mid.y) * up.x) < 0.9 * d)
            lab.at<cv::Vec3f>(y, x)[0] *= 0.6f;
      cv::cvtColor(lab, painted, cv::COLOR_Lab2BGR);
      painted.convertTo(painted, CV_8UC3, 255);
      const Portrait again =
          make_portrait(library(), stats(), p.face, painted, p.face, {}, {}, "t");
      ++hair_tried;
      if (again.sampled.sampled.contains("hair") &&
          again.sampled.sampled.at("hair").lab.l < hair.l - 3)
        ++darker;
      EXPECT_LT(
          ciede2000(again.sampled.sampled.at("skin").lab, made.sampled.sampled.at("skin").lab), 3)
          << p.path;
    }
  }
  std::printf("[ figures  ] skin shifted redder on %d faces: sampled redder on %d\n", skin_tried,
              redder);
  std::printf(
      "[ figures  ] glasses painted on %d faces: seen on %d; a beard painted on %d: seen on "
      "%d; hair darkened on %d: sampled darker on %d\n",
      glasses_tried, glasses_seen, beard_tried, beard_seen, hair_tried, darker);
  ASSERT_GE(glasses_tried, 10);
  ASSERT_GE(beard_tried, 10);
  EXPECT_GE(glasses_seen, glasses_tried * 9 / 10);
  EXPECT_GE(beard_seen, beard_tried * 9 / 10);
  EXPECT_GE(darker, hair_tried * 9 / 10);
  EXPECT_GE(redder, skin_tried * 9 / 10);
}

// Measure 2 of issue 16 on the image classes, over the frontal AFW faces:
// every variant chosen at least once, none for more than 35% of the faces
// ("none" of beard and glasses aside), and two people differ in >= 3 of
// all eight classes on average.
TEST(ImageMatch, DifferentPeopleGetDifferentHairBeardsAndGlasses) {
  const auto photos = frontal_photos();
  ASSERT_GE(photos.size(), 100u) << "landmarks/afw photos missing (TOONFACE_DATA)";
  std::map<std::string, std::map<std::string, int>> counts;
  std::vector<std::map<std::string, std::string>> all;
  for (const Photo& p : photos) {
    all.push_back(chosen(p));
    for (const auto& [organ_class, variant] : all.back()) ++counts[organ_class][variant];
  }
  for (const char* name : {"hair", "beard", "glasses"}) {
    std::printf("[ figures  ] %s:", name);
    for (const auto& [variant, n] : counts[name]) std::printf(" %s %d", variant.c_str(), n);
    std::printf("\n");
    for (const Variant& v : library().of(name).variants) {
      const int n = counts[name][v.name];
      EXPECT_GE(n, 1) << name << "=" << v.name << " is never chosen";
      if (v.name != "none") {
        EXPECT_LE(n, 0.35 * static_cast<double>(photos.size()))
            << name << "=" << v.name << " chosen for " << n << " of " << photos.size();
      }
    }
  }
  double differing = 0;
  int pairs = 0;
  for (std::size_t i = 0; i < all.size(); ++i)
    for (std::size_t j = i + 1; j < all.size(); ++j, ++pairs)
      for (const auto& [organ_class, variant] : all[i])
        differing += all[j].at(organ_class) != variant;
  std::printf(
      "[ figures  ] %zu frontal AFW photos: mean differing classes between two: %.2f of 8\n",
      photos.size(), differing / pairs);
  EXPECT_GE(differing / pairs, 3.0);
}

}  // namespace
}  // namespace toonface::portrait
