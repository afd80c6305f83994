#include "avatar/scene.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "common/check.hpp"

namespace toonface::avatar {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kMaxYawDeg = 45;
constexpr double kMaxPitchDeg = 30;
// Above this a warp's bend folds the surface over itself.
constexpr double kMaxBend = 0.45;

double clamp01(double v) {
  return std::clamp(v, 0.0, 1.0);
}

// The part's 0..1 value for a side-specific parameter.
double for_side(Side side, double left, double right) {
  switch (side) {
    case Side::kLeft:
      return left;
    case Side::kRight:
      return right;
    case Side::kNone:
      return 0.5 * (left + right);
  }
  return left;
}

}  // namespace

struct SceneBuilder::Pose {
  RigParams params;
  double sin_yaw, cos_yaw, sin_pitch, cos_pitch, sin_roll, cos_roll;

  Vec3 rotate(Vec3 p) const {
    const double x1 = p.x * cos_yaw - p.z * sin_yaw;
    const double z1 = p.x * sin_yaw + p.z * cos_yaw;
    const double y2 = p.y * cos_pitch + z1 * sin_pitch;
    const double z2 = -p.y * sin_pitch + z1 * cos_pitch;
    return {x1, y2, z2};
  }
};

FrameLayout layout_for(int width_px, int height_px) {
  const double scale = std::min(height_px / 3.3, width_px / 3.6);
  return {scale, width_px / 2.0, height_px * 0.47};
}

SceneBuilder::SceneBuilder(Character character, int width_px, int height_px, bool antialias)
    : character_(std::move(character)),
      layout_(layout_for(width_px, height_px)),
      mesh_(antialias ? 1.0 : 0.0) {
  TOONFACE_CHECK(width_px >= 1 && height_px >= 1, "SceneBuilder needs a non-empty frame");
}

SceneBuilder::Pose SceneBuilder::pose_for(const RigParams& params) const {
  const double yaw = std::clamp(params.yaw_deg, -kMaxYawDeg, kMaxYawDeg) * kDegToRad;
  const double pitch = std::clamp(params.pitch_deg, -kMaxPitchDeg, kMaxPitchDeg) * kDegToRad;
  const double roll = params.roll_deg * kDegToRad;
  return {params,          std::sin(yaw),  std::cos(yaw), std::sin(pitch),
          std::cos(pitch), std::sin(roll), std::cos(roll)};
}

std::vector<int> SceneBuilder::order_for(const Pose& pose) const {
  const auto& parts = character_.parts;
  std::vector<double> key(parts.size());
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const Part& p = parts[i];
    key[i] = p.attachment == Attachment::kBody ? p.anchor.z : pose.rotate(p.anchor).z;
  }
  std::vector<int> order(parts.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key[a] < key[b]; });
  return order;
}

std::vector<std::string> SceneBuilder::draw_order(const RigParams& params) const {
  std::vector<std::string> names;
  for (int i : order_for(pose_for(params))) names.push_back(character_.parts[i].name);
  return names;
}

std::span<const Vertex> SceneBuilder::build(const RigParams& params) {
  const Pose pose = pose_for(params);
  const double scale = layout_.px_per_unit;
  const Vec2 radii = character_.head_radii;
  const Vec2 pivot = character_.neck_pivot;
  mesh_.clear();

  // Bends a point of the face surface: the middle moves by about
  // surface_depth * sin(angle) while the outline ellipse stays put, which
  // compresses the far side and stretches the near one.
  auto surface_warp = [&](Vec2 p) {
    const double depth = character_.surface_depth;
    Vec2 out = p;
    const double w = radii.x * std::sqrt(std::max(0.04, 1 - (p.y / radii.y) * (p.y / radii.y)));
    const double u = p.x / w;
    if (std::abs(u) < 1) {
      const double bend = std::clamp(-depth * pose.sin_yaw / w, -kMaxBend, kMaxBend);
      out.x += w * bend * (1 - u * u);
    }
    const double h = radii.y * std::sqrt(std::max(0.04, 1 - (p.x / radii.x) * (p.x / radii.x)));
    const double v = p.y / h;
    if (std::abs(v) < 1) {
      const double bend = std::clamp(depth * pose.sin_pitch / h, -kMaxBend, kMaxBend);
      out.y += h * bend * (1 - v * v);
    }
    return out;
  };
  auto to_pixels = [&](Vec2 q, bool roll) {
    if (roll) {
      const Vec2 d = q - pivot;
      q = {pivot.x + d.x * pose.cos_roll + d.y * pose.sin_roll,
           pivot.y - d.x * pose.sin_roll + d.y * pose.cos_roll};
    }
    return Vec2{layout_.centre_x_px + q.x * scale, layout_.centre_y_px - q.y * scale};
  };
  auto ellipse_samples = [&](Vec2 r) {
    const double circumference_px = 2 * std::numbers::pi * std::max(r.x, r.y) * scale;
    return std::clamp(static_cast<int>(circumference_px / 3), 12, 64);
  };

  for (int index : order_for(pose)) {
    const Part& part = character_.parts[index];
    const double open = clamp01(for_side(part.side, params.eye_open_left, params.eye_open_right));
    const double brow = clamp01(for_side(part.side, params.brow_left, params.brow_right));

    // 1. The outline in part-local head units.
    outline_.clear();
    Triangulation how = Triangulation::kFan;
    std::size_t stroke_from = 0;  // stroke outline_[stroke_from, stroke_to)
    std::size_t stroke_to = 0;
    bool stroke_closed = true;
    auto add_band = [&](auto upper_y, auto lower_y, double x0, double x1, int samples) {
      for (int i = 0; i < samples; ++i) {
        const double x = x0 + (x1 - x0) * i / (samples - 1);
        outline_.push_back({x, upper_y(x)});
      }
      for (int i = samples - 1; i >= 0; --i) {
        const double x = x0 + (x1 - x0) * i / (samples - 1);
        outline_.push_back({x, lower_y(x)});
      }
      how = Triangulation::kBand;
    };
    if (const auto* e = std::get_if<EllipseShape>(&part.shape)) {
      const int n = ellipse_samples(e->radii);
      for (int i = 0; i < n; ++i) {
        const double t = 2 * std::numbers::pi * i / n;
        outline_.push_back(
            {e->centre.x + e->radii.x * std::cos(t), e->centre.y + e->radii.y * std::sin(t)});
      }
    } else if (const auto* poly = std::get_if<PolygonShape>(&part.shape)) {
      outline_.assign(poly->points.begin(), poly->points.end());
      how = poly->triangulation;
    } else if (const auto* band = std::get_if<BandShape>(&part.shape)) {
      TOONFACE_CHECK(band->upper.size() == band->lower.size(), "band curves differ in length");
      outline_.assign(band->upper.begin(), band->upper.end());
      outline_.insert(outline_.end(), band->lower.rbegin(), band->lower.rend());
      how = Triangulation::kBand;
    } else if (const auto* lid = std::get_if<EyelidShape>(&part.shape)) {
      const Vec2 r = lid->eye_radii;
      const double rx = r.x + lid->margin, ry = r.y + lid->margin;
      const double edge = 2 * open - 1;  // lid edge height as a fraction of ry
      auto cap = [&](double x) { return ry * std::sqrt(std::max(0.0, 1 - (x / rx) * (x / rx))); };
      // Past the eye's corners the lid only grows in as it closes, so an
      // open eye keeps its whole outline.
      auto lower = [&](double x) {
        if (std::abs(x) > r.x) return cap(x) * open;
        return std::min(cap(x), edge * r.y * std::sqrt(1 - (x / r.x) * (x / r.x)));
      };
      add_band(cap, lower, -rx, rx, std::max(8, ellipse_samples(r) / 2));
      // The lash line runs along the lid's edge over the eye only, not the
      // flat ends past its corners.
      stroke_from = outline_.size() / 2;
      while (stroke_from < outline_.size() && outline_[stroke_from].x > r.x) ++stroke_from;
      stroke_to = stroke_from;
      while (stroke_to < outline_.size() && outline_[stroke_to].x >= -r.x) ++stroke_to;
      stroke_closed = false;
    } else if (const auto* mouth = std::get_if<MouthShape>(&part.shape)) {
      const double smile = clamp01(params.smile);
      const double mouth_open = clamp01(params.mouth_open);
      const double half_width = mouth->half_width * (1 + 0.15 * smile - 0.2 * mouth_open);
      const double corner = mouth->rest_corner_lift + mouth->smile_corner_lift * smile;
      const double centre = -0.02 * smile;
      auto upper = [&](double x) {
        const double u = x / half_width;
        return centre + (corner - centre) * u * u;
      };
      auto lower = [&](double x) {
        const double u = x / half_width;
        const double gap = 1 - u * u;
        return upper(x) - mouth->max_open * mouth_open * std::pow(gap, 0.7) - 0.06 * smile * gap;
      };
      add_band(upper, lower, -half_width, half_width, 24);
    }
    if (outline_.size() < 2) continue;
    if (stroke_to == 0) stroke_to = outline_.size();
    if (part.blink_squash > 0) {
      const double squash = 1 - part.blink_squash * (1 - open);
      for (Vec2& p : outline_) p.y *= squash;
    }

    // 2. Pose every vertex and take it to pixels.
    double fx = 1, fy = 1;
    if (part.decal) {
      const double theta = std::atan2(part.anchor.x, part.anchor.z);
      const double beta = std::atan2(part.anchor.y, part.anchor.z);
      const double facing_x = std::cos(theta) * pose.cos_yaw + std::sin(theta) * pose.sin_yaw;
      const double facing_y = std::cos(beta) * pose.cos_pitch - std::sin(beta) * pose.sin_pitch;
      if (facing_x <= 0.05 || facing_y <= 0.05) continue;  // turned away from the viewer
      fx = std::clamp(facing_x / std::cos(theta), 0.2, 1.3);
      fy = std::clamp(facing_y / std::cos(beta), 0.2, 1.3);
    }
    const Vec3 rotated = pose.rotate(part.anchor);
    for (Vec2& p : outline_) {
      switch (part.attachment) {
        case Attachment::kBody:
          p = to_pixels(Vec2{part.anchor.x, part.anchor.y} + p, false);
          break;
        case Attachment::kRigid:
          p = to_pixels({rotated.x + p.x * fx, rotated.y + (p.y + part.brow_lift * brow) * fy},
                        true);
          break;
        case Attachment::kSurface:
          p = to_pixels(surface_warp(Vec2{part.anchor.x, part.anchor.y} + p), true);
          break;
      }
    }

    // 3. Tessellate: fill, then the stroke over its edge.
    const bool has_stroke = part.stroke_width > 0 && part.stroke.a > 0;
    mesh_.fill(outline_, how, part.fill, !has_stroke);
    if (has_stroke) {
      const double width_px = part.stroke_width * scale;
      mesh_.stroke(std::span<const Vec2>(outline_).subspan(stroke_from, stroke_to - stroke_from),
                   stroke_closed, width_px, part.stroke);
    }
  }
  return mesh_.vertices();
}

}  // namespace toonface::avatar
