#include "portrait/image_features.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "common/check.hpp"

namespace toonface::portrait {
namespace {

constexpr std::array<std::string_view, 5> kHairNames = {"crown", "fringe", "temples", "sides",
                                                        "below_jaw"};
constexpr std::array<std::string_view, 3> kBeardNames = {"moustache", "chin", "jaw"};
constexpr std::array<std::string_view, 2> kGlassesNames = {"bridge", "rims"};

// The resampled face: 40 px per IOD (a 40 px face has an IOD of about 16 px:
// small faces are enlarged, which blurs rather than invents), x from -2.6 to
// 2.6 IOD and y from -2.8 (above the eyes) to 3.0.
constexpr double kPxPerIod = 40;
constexpr double kLeftIod = -2.6, kTopIod = -2.8;
const cv::Size kCropSize(208, 232);

constexpr double kHairNear = 20;      // CIEDE2000 to the hair colour, at most
constexpr double kSkinFar = 10;       // ... to the skin's, at least
constexpr double kDarkerNoHair = 20;  // L below the skin, hair colour unknown
constexpr double kEdgePerPx = 5;      // |dL/dy| per resampled pixel

using Poly = std::vector<Point>;  // face frame, IOD

Poly rect(double x0, double x1, double y0, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

// The band between two landmark lines, from `near` to `far` of the way
// from the first line to the second (pairs in order along the lines): a
// region between organs that keeps off both, whatever the mouth does.
Poly between(const FacePoints& f, std::initializer_list<std::pair<int, int>> pairs, double near,
             double far) {
  Poly out;
  auto at = [&](std::pair<int, int> p, double t) {
    return Point{f[p.first].x + t * (f[p.second].x - f[p.first].x),
                 f[p.first].y + t * (f[p.second].y - f[p.first].y)};
  };
  for (const auto& p : pairs) out.push_back(at(p, near));
  for (auto it = std::rbegin(pairs); it != std::rend(pairs); ++it) out.push_back(at(*it, far));
  return out;
}

struct Crop {
  cv::Mat lab;     // CV_32FC3, L 0..100
  cv::Mat valid;   // CV_8UC1: inside the photo
  cv::Mat edge_y;  // CV_32FC1: |dL/dy| per pixel
};

// The face resampled into its own frame (see kPxPerIod), white-balanced.
Crop resample(const cv::Mat& bgr, const Point& mid, const Point& u, double iod,
              const std::array<double, 3>& gains) {
  const double k = kPxPerIod / iod;
  const Point d{-u.y, u.x};  // toward the chin
  const double cx = -kLeftIod * kPxPerIod, cy = -kTopIod * kPxPerIod;
  cv::Matx23d m(k * u.x, k * u.y, cx - k * (mid.x * u.x + mid.y * u.y),  //
                k * d.x, k * d.y, cy - k * (mid.x * d.x + mid.y * d.y));
  // Shrinking a big face: blurred first, so the resampling does not alias
  // (its edges would otherwise depend on the face's size).
  cv::Mat source = bgr;
  cv::Rect roi(0, 0, bgr.cols, bgr.rows);
  if (k < 0.75) {
    cv::Matx23d inverse;
    cv::invertAffineTransform(m, inverse);
    std::vector<cv::Point2f> corners;
    for (const cv::Point2d c :
         {cv::Point2d(0, 0), cv::Point2d(kCropSize.width, 0), cv::Point2d(0, kCropSize.height),
          cv::Point2d(kCropSize.width, kCropSize.height)})
      corners.emplace_back(
          static_cast<float>(inverse(0, 0) * c.x + inverse(0, 1) * c.y + inverse(0, 2)),
          static_cast<float>(inverse(1, 0) * c.x + inverse(1, 1) * c.y + inverse(1, 2)));
    roi = cv::boundingRect(corners) & roi;
    if (roi.area() > 0) {
      cv::GaussianBlur(bgr(roi), source, cv::Size(), 0.45 / k);
      m(0, 2) += k * (u.x * roi.x + u.y * roi.y);
      m(1, 2) += k * (d.x * roi.x + d.y * roi.y);
    }
  }
  Crop crop;
  cv::Mat resampled;
  cv::warpAffine(source, resampled, m, kCropSize, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::warpAffine(cv::Mat(source.size(), CV_8UC1, cv::Scalar(255)), crop.valid, m, kCropSize,
                 cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat f;
  resampled.convertTo(f, CV_32FC3, 1.0 / 255);
  f = f.mul(cv::Scalar(gains[0], gains[1], gains[2]));
  cv::min(f, 1.0, f);
  cv::cvtColor(f, crop.lab, cv::COLOR_BGR2Lab);
  cv::Mat l;
  cv::extractChannel(crop.lab, l, 0);
  cv::Sobel(l, crop.edge_y, CV_32F, 0, 1, 3, 1.0 / 8);
  crop.edge_y = cv::abs(crop.edge_y);
  return crop;
}

// Calls `each(y, x)` for the crop's pixels inside the regions and the photo;
// returns the count inside the regions and the count of those in the photo.
std::pair<int, int> for_each_in(const Crop& crop, const std::vector<Poly>& regions,
                                const std::function<void(int, int)>& each) {
  cv::Mat mask = cv::Mat::zeros(kCropSize, CV_8UC1);
  std::vector<std::vector<cv::Point>> px;
  for (const Poly& r : regions) {
    px.emplace_back();
    for (const Point& p : r)
      px.back().emplace_back(static_cast<int>(std::lround((p.x - kLeftIod) * kPxPerIod)),
                             static_cast<int>(std::lround((p.y - kTopIod) * kPxPerIod)));
  }
  cv::fillPoly(mask, px, cv::Scalar(255));
  int inside = 0, in_photo = 0;
  for (int y = 0; y < mask.rows; ++y) {
    const auto* m = mask.ptr<std::uint8_t>(y);
    const auto* v = crop.valid.ptr<std::uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (m[x] == 0) continue;
      ++inside;
      if (v[x] == 0) continue;
      ++in_photo;
      each(y, x);
    }
  }
  return {inside, in_photo};
}

constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();

bool enough(std::pair<int, int> counts) {
  return counts.first > 0 && counts.second * 2 >= counts.first;
}

double fraction(const Crop& crop, const std::vector<Poly>& regions,
                const std::function<bool(const cv::Vec3f&, float)>& counts) {
  int hits = 0;
  const auto n = for_each_in(crop, regions, [&](int y, int x) {
    hits += counts(crop.lab.at<cv::Vec3f>(y, x), crop.edge_y.at<float>(y, x)) ? 1 : 0;
  });
  return enough(n) ? static_cast<double>(hits) / n.second : kUnknown;
}

double median_darkness(const Crop& crop, const std::vector<Poly>& regions, double skin_l) {
  std::vector<double> deficit;
  const auto n = for_each_in(crop, regions, [&](int y, int x) {
    deficit.push_back(std::max(0.0, skin_l - crop.lab.at<cv::Vec3f>(y, x)[0]));
  });
  if (!enough(n)) return kUnknown;
  std::nth_element(deficit.begin(),
                   deficit.begin() + static_cast<std::ptrdiff_t>(deficit.size() / 2),
                   deficit.end());
  return deficit[deficit.size() / 2];
}

}  // namespace

std::string_view image_class_name(ImageClass c) {
  switch (c) {
    case ImageClass::kHair:
      return "hair";
    case ImageClass::kBeard:
      return "beard";
    case ImageClass::kGlasses:
      return "glasses";
  }
  return "";
}

std::optional<ImageClass> image_class_from_name(std::string_view name) {
  for (ImageClass c : kImageClasses)
    if (image_class_name(c) == name) return c;
  return std::nullopt;
}

std::span<const std::string_view> image_feature_names(ImageClass c) {
  switch (c) {
    case ImageClass::kHair:
      return kHairNames;
    case ImageClass::kBeard:
      return kBeardNames;
    case ImageClass::kGlasses:
      return kGlassesNames;
  }
  return {};
}

std::optional<FeatureColours> feature_colours(const FaceColours& sampled) {
  const auto skin = sampled.sampled.find("skin");
  if (skin == sampled.sampled.end()) return std::nullopt;
  FeatureColours c;
  c.skin = skin->second.lab;
  if (const auto hair = sampled.sampled.find("hair"); hair != sampled.sampled.end())
    c.hair = hair->second.lab;
  c.gains = sampled.gains;
  return c;
}

std::optional<ImageFeatures> measure_image_features(const cv::Mat& bgr, const FacePoints& face,
                                                    const FeatureColours& colours) {
  TOONFACE_CHECK(bgr.type() == CV_8UC3, "measure_image_features(): expected a BGR image");
  const std::optional<FacePoints> ff = in_face_frame(face);
  if (!ff || bgr.empty()) return std::nullopt;
  Point left{0, 0}, right{0, 0};
  for (int i = 0; i < 6; ++i) {
    left.x += face[36 + i].x / 6, left.y += face[36 + i].y / 6;
    right.x += face[42 + i].x / 6, right.y += face[42 + i].y / 6;
  }
  const double iod = std::hypot(right.x - left.x, right.y - left.y);
  const Point u{(right.x - left.x) / iod, (right.y - left.y) / iod};
  const Point mid{(left.x + right.x) / 2, (left.y + right.y) / 2};
  const Crop crop = resample(bgr, mid, u, iod, colours.gains);
  const FacePoints& f = *ff;

  const auto is_hair = [&](const cv::Vec3f& p, float) {
    const Lab lab{p[0], p[1], p[2]};
    const double to_skin = ciede2000(lab, colours.skin);
    if (to_skin <= kSkinFar) return false;
    if (!colours.hair) return lab.l < colours.skin.l - kDarkerNoHair;
    const double to_hair = ciede2000(lab, *colours.hair);
    return to_hair < kHairNear && to_hair < to_skin;
  };

  double brow_y = 0;
  for (int i = 17; i <= 26; ++i) brow_y += f[i].y / 10;
  const double mouth_y = (f[48].y + f[54].y) / 2, chin_y = f[8].y;
  auto both = [](double x0, double x1, double y0, double y1) {  // a left region and its mirror
    return std::vector<Poly>{rect(x0, x1, y0, y1), rect(-x1, -x0, y0, y1)};
  };
  // The face's edge on each side, as the mean of the two sides (a region
  // pair stays symmetric about the face's midline).
  const double edge_eyes = (f[16].x - f[0].x) / 2, edge_cheeks = (f[14].x - f[2].x) / 2,
               edge_jaw = (f[12].x - f[4].x) / 2;

  ImageFeatures out;
  auto& hair = out.values[static_cast<int>(ImageClass::kHair)];
  hair.push_back(fraction(crop, {rect(-0.7, 0.7, brow_y - 1.35, brow_y - 0.9)}, is_hair));
  hair.push_back(fraction(crop, {rect(-0.55, 0.55, brow_y - 0.6, brow_y - 0.15)}, is_hair));
  hair.push_back(
      fraction(crop, both(-edge_eyes - 0.45, -edge_eyes - 0.05, brow_y - 0.9, brow_y), is_hair));
  hair.push_back(
      fraction(crop, both(-edge_cheeks - 0.45, -edge_cheeks - 0.05, 0.1, mouth_y), is_hair));
  hair.push_back(fraction(
      crop, both(-edge_jaw - 0.55, -edge_jaw - 0.05, chin_y - 0.25, chin_y + 0.35), is_hair));

  // Darkness relative to the hair's: a blond beard on fair skin is as much
  // a beard as a black one on olive skin.
  const double hair_l = colours.hair ? colours.hair->l : colours.skin.l - 40;
  const double span = std::max(10.0, colours.skin.l - hair_l);
  auto darkness = [&](const std::vector<Poly>& regions) {
    const double d = median_darkness(crop, regions, colours.skin.l);
    return std::isnan(d) ? d : std::min(1.5, d / span);
  };
  auto& beard = out.values[static_cast<int>(ImageClass::kBeard)];
  // From the nose's base to the upper lip; from the lower lip to the chin;
  // from the mouth's corners out to the jaw line.
  beard.push_back(
      darkness({between(f, {{31, 49}, {32, 50}, {33, 51}, {34, 52}, {35, 53}}, 0.25, 0.8)}));
  beard.push_back(
      darkness({between(f, {{59, 6}, {58, 7}, {57, 8}, {56, 9}, {55, 10}}, 0.3, 0.85)}));
  beard.push_back(darkness(
      {between(f, {{48, 3}, {59, 5}}, 0.3, 0.85), between(f, {{55, 11}, {54, 13}}, 0.3, 0.85)}));

  const auto is_edge = [](const cv::Vec3f&, float edge) { return edge > kEdgePerPx; };
  auto& glasses = out.values[static_cast<int>(ImageClass::kGlasses)];
  glasses.push_back(fraction(crop, {rect(f[39].x + 0.06, f[42].x - 0.06, -0.22, 0.1)}, is_edge));
  const double lid_l = std::max(f[40].y, f[41].y), lid_r = std::max(f[46].y, f[47].y);
  glasses.push_back(fraction(crop,
                             {rect(f[36].x, f[39].x, lid_l + 0.08, lid_l + 0.3),
                              rect(f[42].x, f[45].x, lid_r + 0.08, lid_r + 0.3)},
                             is_edge));
  return out;
}

}  // namespace toonface::portrait
