#include "portrait/portrait.hpp"

#include <cmath>
#include <cstdio>

#include "common/check.hpp"

namespace toonface::portrait {
namespace {

// A real face's eye openness (height per width) is 0.26 +- 0.09 over the
// frontal 300-W faces (models/portrait/face_stats.json); below 0.12 the
// lids are (nearly) shut.
constexpr double kMinEyeOpenness = 0.12;

double mouth_gap(const FacePoints& f) {
  const double width = std::hypot(f[54].x - f[48].x, f[54].y - f[48].y);
  const double gap = (std::hypot(f[61].x - f[67].x, f[61].y - f[67].y) +
                      std::hypot(f[62].x - f[66].x, f[62].y - f[66].y) +
                      std::hypot(f[63].x - f[65].x, f[63].y - f[65].y)) /
                     3;
  return width > 0 ? gap / width : 0;
}

}  // namespace

std::optional<std::string> why_not_portrait(const FacePoints& face) {
  const auto turn = turn_measure(face);
  const auto eyes = describe(Organ::kEyes, face);
  if (!turn || !eyes) return "the landmarks cannot be measured";
  if (*turn > kMaxFrontalTurn) {
    char text[160];
    std::snprintf(
        text, sizeof text,
        "the face is turned too far (about %.0f degrees); a portrait needs a frontal view",
        *turn * 100);
    return std::string(text);
  }
  if ((*eyes)[1] < kMinEyeOpenness) return "the eyes are closed; a portrait needs them open";
  return std::nullopt;
}

double portrait_frame_score(const FacePoints& face) {
  const auto turn = turn_measure(face);
  const auto eyes = describe(Organ::kEyes, face);
  if (!turn || !eyes) return -1e9;
  // Turned by 0.05 (about 5 deg) costs what a shut mouth gains; eyes count
  // until they are as open as most people's.
  return -*turn * 10 + std::min((*eyes)[1], 0.26) * 4 - mouth_gap(face) * 5;
}

FacePoints mean_face(const std::vector<FacePoints>& faces) {
  TOONFACE_CHECK(!faces.empty(), "mean_face(): no faces");
  FacePoints mean{};
  int n = 0;
  for (const FacePoints& f : faces) {
    const auto aligned = in_face_frame(f);
    TOONFACE_CHECK(aligned.has_value(), "mean_face(): a face cannot be measured");
    for (int i = 0; i < kFacePointCount; ++i)
      mean[i].x += (*aligned)[i].x, mean[i].y += (*aligned)[i].y;
    ++n;
  }
  for (Point& p : mean) p.x /= n, p.y /= n;
  return mean;
}

Portrait make_portrait(const OrganLibrary& library, const FaceStats& stats, const FacePoints& shape,
                       const cv::Mat& bgr, const FacePoints& colour_face,
                       const OrganOverrides& overrides, const Colours& colours,
                       const std::string& name) {
  Portrait p;
  p.sampled = sample_colours(bgr, colour_face);
  std::optional<ImageFeatures> features;
  if (const auto fc = feature_colours(p.sampled))
    features = measure_image_features(bgr, colour_face, *fc);
  p.choices = match_organs(library, stats, shape, features ? &*features : nullptr, overrides);
  for (const auto& [key, value] : palette_from(p.sampled))
    if (library.palette.contains(key)) p.colours[key] = value;
  for (const auto& [key, value] : colours) p.colours[key] = value;
  p.rig = compose_rig(library, p.choices, p.colours, name);
  return p;
}

nlohmann::ordered_json portrait_report(const OrganLibrary& library, const Portrait& portrait) {
  nlohmann::ordered_json r;
  r["format"] = "toonface-portrait-report";
  r["version"] = 1;
  for (std::size_t i = 0; i < portrait.choices.size(); ++i) {
    const OrganChoice& c = portrait.choices[i];
    const OrganClass& oc = library.classes[i];
    nlohmann::ordered_json o;
    o["variant"] = c.variant;
    o["chosen_by"] = c.by_hand          ? "hand"
                     : c.from_landmarks ? "landmarks"
                     : c.from_image     ? "image"
                                        : "default";
    if (!c.values.empty()) {
      nlohmann::ordered_json d;
      const auto names = oc.organ ? descriptor_names(*oc.organ) : image_feature_names(*oc.image);
      // An unknown feature (outside the photo) is null.
      auto rounded = [](double v, double unit) {
        return std::isfinite(v) ? nlohmann::ordered_json(std::round(v / unit) * unit)
                                : nlohmann::ordered_json();
      };
      for (std::size_t k = 0; k < c.values.size(); ++k)
        d[std::string(names[k])] = {{"value", rounded(c.values[k], 1e-4)},
                                    {"z", rounded(c.z[k], 1e-3)}};
      o[oc.organ ? "descriptors" : "image_features"] = d;
      nlohmann::ordered_json dist;
      for (const auto& [variant, distance] : c.distances)
        dist[variant] = std::round(distance * 1e3) / 1e3;
      o["distances"] = dist;
    }
    r["organs"][c.organ_class] = o;
  }
  nlohmann::ordered_json colours;
  for (const auto& [key, s] : portrait.sampled.sampled)
    colours[key] = {{"hex", s.hex},
                    {"lab",
                     {std::round(s.lab.l * 10) / 10, std::round(s.lab.a * 10) / 10,
                      std::round(s.lab.b * 10) / 10}},
                    {"pixels", s.pixels}};
  r["sampled_colours"] = colours;
  r["grey_photo"] = portrait.sampled.grey_photo;
  r["white_balance_gains_bgr"] = {std::round(portrait.sampled.gains[0] * 1e3) / 1e3,
                                  std::round(portrait.sampled.gains[1] * 1e3) / 1e3,
                                  std::round(portrait.sampled.gains[2] * 1e3) / 1e3};
  r["palette"] = portrait.colours;
  return r;
}

}  // namespace toonface::portrait
