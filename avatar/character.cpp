#include "avatar/character.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace toonface::avatar {
namespace {

constexpr double kPi = std::numbers::pi;

// Palette.
constexpr Rgba kSkin = rgb255(255, 221, 189);
constexpr Rgba kSkinShade = rgb255(240, 192, 160);
constexpr Rgba kInk = rgb255(74, 46, 40);
constexpr Rgba kHair = rgb255(104, 62, 40);
constexpr Rgba kHairInk = rgb255(58, 33, 24);
constexpr Rgba kBrow = rgb255(88, 52, 34);
constexpr Rgba kEyeWhite = rgb255(255, 255, 255);
constexpr Rgba kIris = rgb255(74, 132, 196);
constexpr Rgba kPupil = rgb255(28, 28, 40);
constexpr Rgba kMouth = rgb255(160, 44, 60);
constexpr Rgba kBlush = rgb255(255, 128, 140, 0.45f);
constexpr Rgba kShirt = rgb255(250, 176, 60);

constexpr double kStroke = 0.024;

// Round face with a softly narrowing jaw, counter-clockwise.
std::vector<Vec2> face_outline() {
  std::vector<Vec2> pts;
  constexpr int kSamples = 96;
  for (int i = 0; i < kSamples; ++i) {
    const double t = 2 * kPi * i / kSamples;
    const double s = std::sin(t);
    const double c = std::cos(t);
    if (s >= 0) {
      pts.push_back({1.0 * c, 1.05 * s});
    } else {
      pts.push_back({c * (1.0 - 0.16 * s * s), 1.0 * s});
    }
  }
  return pts;
}

// Hair behind the head: an ellipse cap cut by a chord at jaw height.
std::vector<Vec2> hair_back_outline() {
  std::vector<Vec2> pts;
  constexpr int kSamples = 72;
  const double a0 = -38.0 * kPi / 180, a1 = kPi - a0;
  for (int i = 0; i <= kSamples; ++i) {
    const double a = a0 + (a1 - a0) * i / kSamples;
    pts.push_back({1.14 * std::cos(a), 0.06 + 1.2 * std::sin(a)});
  }
  return pts;
}

// The fringe: from the crown down to a scalloped edge over the forehead.
BandShape fringe() {
  BandShape band;
  constexpr int kSamples = 81;
  constexpr double kHalf = 1.06;
  for (int i = 0; i < kSamples; ++i) {
    const double x = -kHalf + 2 * kHalf * i / (kSamples - 1);
    const double ux = x / kHalf;
    const double top = 0.07 + 1.15 * std::sqrt(std::max(0.0, 1 - ux * ux));
    // Five locks: each scallop is a rounded arc with a point between locks.
    const double lock = std::abs(std::sin(2.5 * kPi * (ux + 1)));
    const double bottom = 0.64 - 0.6 * std::pow(std::abs(ux), 2.6) - 0.13 * lock;
    band.upper.push_back({x, top});
    band.lower.push_back({x, std::min(top, bottom)});
  }
  return band;
}

// A brow for the image's left eye: thick at the inner end, tapering out.
BandShape left_brow() {
  BandShape band;
  constexpr int kSamples = 24;
  constexpr double kHalf = 0.16;
  for (int i = 0; i < kSamples; ++i) {
    const double u = -1 + 2.0 * i / (kSamples - 1);  // -1 outer .. +1 inner
    const double mid = 0.045 * (1 - u * u) + 0.012 * u;
    const double half_thick = 0.012 + 0.018 * (0.5 + 0.5 * u) * std::sqrt(1 - 0.9 * u * u);
    band.upper.push_back({kHalf * u, mid + half_thick});
    band.lower.push_back({kHalf * u, mid - half_thick});
  }
  return band;
}

// Shoulders with a rounded neckline, running off the bottom of the frame.
BandShape shoulders() {
  BandShape band;
  constexpr int kSamples = 49;
  constexpr double kHalf = 1.9;
  for (int i = 0; i < kSamples; ++i) {
    const double x = -kHalf + 2 * kHalf * i / (kSamples - 1);
    const double ux = x / kHalf;
    const double y = -1.22 - 0.55 * std::pow(std::abs(ux), 2.2) - 0.16 * std::exp(-x * x / 0.07);
    band.upper.push_back({x, y});
    band.lower.push_back({x, -4.0});
  }
  return band;
}

std::vector<Vec2> rectangle(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

}  // namespace

Part mirrored(const Part& part, std::string name) {
  Part out = part;
  out.name = std::move(name);
  out.anchor.x = -part.anchor.x;
  out.side = part.side == Side::kLeft    ? Side::kRight
             : part.side == Side::kRight ? Side::kLeft
                                         : Side::kNone;
  auto flip = [](std::vector<Vec2> pts) {
    for (auto& p : pts) p.x = -p.x;
    return pts;
  };
  if (auto* e = std::get_if<EllipseShape>(&out.shape)) {
    e->centre.x = -e->centre.x;
  } else if (auto* p = std::get_if<PolygonShape>(&out.shape)) {
    p->points = flip(p->points);
    std::reverse(p->points.begin(), p->points.end());  // keep the winding
  } else if (auto* b = std::get_if<BandShape>(&out.shape)) {
    b->upper = flip(b->upper);
    b->lower = flip(b->lower);
    std::reverse(b->upper.begin(), b->upper.end());  // keep left->right
    std::reverse(b->lower.begin(), b->lower.end());
  }
  return out;
}

Character default_character() {
  Character c;
  c.name = "kid";
  auto& parts = c.parts;

  parts.push_back({.name = "neck",
                   .shape = PolygonShape{rectangle(-0.27, -1.6, 0.27, -0.5), Triangulation::kFan},
                   .anchor = {0, 0, -3.0},
                   .attachment = Attachment::kBody,
                   .fill = kSkinShade,
                   .stroke = kInk,
                   .stroke_width = kStroke});
  parts.push_back({.name = "shoulders",
                   .shape = shoulders(),
                   .anchor = {0, 0, -2.9},
                   .attachment = Attachment::kBody,
                   .fill = kShirt,
                   .stroke = kInk,
                   .stroke_width = kStroke});
  parts.push_back({.name = "hair_back",
                   .shape = PolygonShape{hair_back_outline(), Triangulation::kFan},
                   .anchor = {0, 0, -0.8},
                   .fill = kHair,
                   .stroke = kHairInk,
                   .stroke_width = kStroke});

  const Part ear_left{.name = "ear_left",
                      .shape = EllipseShape{{0, 0}, {0.15, 0.2}},
                      .anchor = {-0.96, -0.08, -0.3},
                      .fill = kSkin,
                      .stroke = kInk,
                      .stroke_width = kStroke};
  const Part inner_ear_left{.name = "inner_ear_left",
                            .shape = EllipseShape{{0.02, 0}, {0.07, 0.11}},
                            .anchor = ear_left.anchor,
                            .fill = kSkinShade};
  parts.push_back(ear_left);
  parts.push_back(inner_ear_left);
  parts.push_back(mirrored(ear_left, "ear_right"));
  parts.push_back(mirrored(inner_ear_left, "inner_ear_right"));

  parts.push_back({.name = "face",
                   .shape = PolygonShape{face_outline(), Triangulation::kFan},
                   .anchor = {0, 0, 0},
                   .attachment = Attachment::kSurface,
                   .fill = kSkin,
                   .stroke = kInk,
                   .stroke_width = kStroke});

  const Part blush_left{.name = "blush_left",
                        .shape = EllipseShape{{0, 0}, {0.14, 0.075}},
                        .anchor = {-0.58, -0.3, 0.55},
                        .decal = true,
                        .fill = kBlush};
  parts.push_back(blush_left);
  parts.push_back(mirrored(blush_left, "blush_right"));

  parts.push_back({.name = "nose",
                   .shape = EllipseShape{{0, 0}, {0.06, 0.042}},
                   .anchor = {0, -0.24, 1.0},
                   .decal = true,
                   .fill = kSkinShade});

  parts.push_back({.name = "mouth",
                   .shape = MouthShape{},
                   .anchor = {0, -0.52, 0.78},
                   .decal = true,
                   .fill = kMouth,
                   .stroke = kInk,
                   .stroke_width = kStroke});

  // One eye, drawn back to front; all its parts share the anchor so the
  // draw order inside the eye never changes.
  const Vec3 eye_anchor{-0.37, -0.02, 0.72};
  const Vec2 eye_radii{0.14, 0.175};
  const std::vector<Part> left_eye = {
      {.name = "eye_white_left",
       .shape = EllipseShape{{0, 0}, eye_radii},
       .anchor = eye_anchor,
       .decal = true,
       .side = Side::kLeft,
       .blink_squash = 0.6,
       .fill = kEyeWhite,
       .stroke = kInk,
       .stroke_width = kStroke},
      {.name = "iris_left",
       .shape = EllipseShape{{0.01, -0.025}, {0.1, 0.115}},
       .anchor = eye_anchor,
       .decal = true,
       .side = Side::kLeft,
       .blink_squash = 0.6,
       .fill = kIris},
      {.name = "pupil_left",
       .shape = EllipseShape{{0.01, -0.025}, {0.055, 0.065}},
       .anchor = eye_anchor,
       .decal = true,
       .side = Side::kLeft,
       .blink_squash = 0.6,
       .fill = kPupil},
      {.name = "highlight_left",
       .shape = EllipseShape{{0.045, 0.03}, {0.032, 0.032}},
       .anchor = eye_anchor,
       .decal = true,
       .side = Side::kLeft,
       .blink_squash = 0.6,
       .fill = kEyeWhite},
      {.name = "lid_left",
       .shape = EyelidShape{eye_radii},
       .anchor = eye_anchor,
       .decal = true,
       .side = Side::kLeft,
       .blink_squash = 0.6,
       .fill = kSkin,
       .stroke = kInk,
       .stroke_width = 1.6 * kStroke},
  };
  for (const Part& p : left_eye) parts.push_back(p);
  for (const Part& p : left_eye) {
    std::string name = p.name.substr(0, p.name.size() - 4) + "right";
    parts.push_back(mirrored(p, std::move(name)));
  }

  parts.push_back({.name = "fringe",
                   .shape = fringe(),
                   .anchor = {0, 0, 0.9},
                   .attachment = Attachment::kSurface,
                   .fill = kHair,
                   .stroke = kHairInk,
                   .stroke_width = kStroke});

  const Part brow_left{.name = "brow_left",
                       .shape = left_brow(),
                       .anchor = {-0.37, 0.3, 0.95},
                       .decal = true,
                       .side = Side::kLeft,
                       .brow_lift = 0.09,
                       .fill = kBrow};
  parts.push_back(brow_left);
  parts.push_back(mirrored(brow_left, "brow_right"));
  return c;
}

}  // namespace toonface::avatar
