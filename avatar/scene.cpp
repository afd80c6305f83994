#include "avatar/scene.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "common/check.hpp"

namespace toonface::avatar {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
// Above this a warp's bend folds the surface over itself.
constexpr double kMaxBend = 0.45;

struct Pose {
  double sin_yaw, cos_yaw, sin_pitch, cos_pitch, sin_roll, cos_roll;

  Vec3 rotate(Vec3 p) const {
    const double x1 = p.x * cos_yaw - p.z * sin_yaw;
    const double z1 = p.x * sin_yaw + p.z * cos_yaw;
    const double y2 = p.y * cos_pitch + z1 * sin_pitch;
    const double z2 = -p.y * sin_pitch + z1 * cos_pitch;
    return {x1, y2, z2};
  }
};

// Segment and fraction of `v` along ascending keys (held past the ends).
std::pair<std::size_t, double> locate(std::span<const double> at, double v) {
  if (at.size() == 1 || v <= at.front()) return {0, 0.0};
  if (v >= at.back()) return {at.size() - 2, 1.0};
  std::size_t k = 0;
  while (k + 2 < at.size() && v >= at[k + 1]) ++k;
  return {k, (v - at[k]) / (at[k + 1] - at[k])};
}

double scalar_at(const ScalarKeys& keys, std::span<const double> values) {
  if (keys.param < 0 || keys.values.size() == 1) return keys.values.front();
  const auto [k, t] = locate(keys.at, values[keys.param]);
  return keys.values[k] + (keys.values[k + 1] - keys.values[k]) * t;
}

// The view key at `angle`, interpolated between its neighbours.
ViewKey view_at(const std::vector<ViewKey>& keys, double angle, std::size_t vertices) {
  std::vector<double> at(keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i) at[i] = keys[i].angle_deg;
  if (keys.size() == 1) return keys[0];
  const auto [k, t] = locate(at, angle);
  const ViewKey& a = keys[k];
  const ViewKey& b = keys[k + 1];
  ViewKey out;
  out.offset = a.offset + (b.offset - a.offset) * t;
  out.scale = a.scale + (b.scale - a.scale) * t;
  out.depth = a.depth + (b.depth - a.depth) * t;
  if (!a.shape.empty() || !b.shape.empty()) {
    out.shape.assign(vertices, Vec2{});
    for (std::size_t i = 0; i < vertices; ++i) {
      const Vec2 sa = a.shape.empty() ? Vec2{} : a.shape[i];
      const Vec2 sb = b.shape.empty() ? Vec2{} : b.shape[i];
      out.shape[i] = sa + (sb - sa) * t;
    }
  }
  return out;
}

bool convex_outline(std::span<const Vec2> pts) {
  const std::size_t n = pts.size();
  int sign = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = pts[i], b = pts[(i + 1) % n], c = pts[(i + 2) % n];
    const double cr = (b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x);
    if (std::abs(cr) < 1e-9) continue;
    const int s = cr > 0 ? 1 : -1;
    if (sign != 0 && s != sign) return false;
    sign = s;
  }
  return true;
}

}  // namespace

FrameLayout layout_for(int width_px, int height_px) {
  const double scale = std::min(height_px / 3.3, width_px / 3.6);
  return {scale, width_px / 2.0, height_px * 0.47};
}

std::vector<double> param_values(const Rig& rig, const RigParams& p) {
  std::vector<double> v(rig.params.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = rig.params[i].rest;
  v[kYaw] = p.yaw_deg;
  v[kPitch] = p.pitch_deg;
  v[kRoll] = p.roll_deg;
  v[kEyeOpenL] = p.eye_open_left;
  v[kEyeOpenR] = p.eye_open_right;
  v[kBrowL] = p.brow_left;
  v[kBrowR] = p.brow_right;
  v[kMouthOpen] = p.mouth_open;
  v[kMouthWide] = p.mouth_wide;
  v[kSmile] = p.smile;
  v[kGazeX] = p.gaze_x;
  v[kGazeY] = p.gaze_y;
  v[kBreath] = p.breath;
  for (const auto& [name, value] : p.extra) {
    const int i = rig.param_index(name);
    if (i >= kStandardParamCount) v[i] = value;
  }
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) v[i] = rig.params[i].rest;
    v[i] = std::clamp(v[i], rig.params[i].min, rig.params[i].max);
  }
  return v;
}

SceneBuilder::SceneBuilder(Rig rig, int width_px, int height_px, bool antialias)
    : rig_(std::move(rig)), layout_(layout_for(width_px, height_px)), mesh_(antialias) {
  TOONFACE_CHECK(width_px >= 1 && height_px >= 1, "SceneBuilder needs a non-empty frame");
  const std::size_t n = rig_.parts.size();
  posed_.resize(n);
  depth_key_.resize(n);
  opacity_.resize(n);
  visible_.resize(n);
}

void SceneBuilder::pose_all(const RigParams& params) {
  const std::vector<double> values = param_values(rig_, params);
  const double yaw_deg = std::clamp(values[kYaw], -rig_.max_yaw_deg, rig_.max_yaw_deg);
  const double pitch_deg = std::clamp(values[kPitch], -rig_.max_pitch_deg, rig_.max_pitch_deg);
  const double yaw = yaw_deg * kDegToRad, pitch = pitch_deg * kDegToRad;
  const double roll = values[kRoll] * kDegToRad;
  const Pose pose{std::sin(yaw),   std::cos(yaw),  std::sin(pitch),
                  std::cos(pitch), std::sin(roll), std::cos(roll)};
  const double scale = layout_.px_per_unit;
  const Vec2 radii = rig_.head_radii;
  const Vec2 pivot = rig_.neck_pivot;

  // Bends a point of the face surface: the middle moves by about
  // surface_depth * sin(angle) while the outline ellipse stays put, which
  // compresses the far side and stretches the near one.
  auto surface_warp = [&](Vec2 p) {
    const double depth = rig_.surface_depth;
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
  auto to_pixels = [&](Vec2 q, bool with_roll) {
    if (with_roll) {
      const Vec2 d = q - pivot;
      q = {pivot.x + d.x * pose.cos_roll + d.y * pose.sin_roll,
           pivot.y - d.x * pose.sin_roll + d.y * pose.cos_roll};
    }
    return Vec2{layout_.centre_x_px + q.x * scale, layout_.centre_y_px - q.y * scale};
  };

  for (std::size_t index = 0; index < rig_.parts.size(); ++index) {
    const Part& part = rig_.parts[index];
    std::vector<Vec2>& pts = posed_[index];
    pts.assign(part.base.begin(), part.base.end());
    const std::size_t n = pts.size();

    // 1. Blendshapes: B = B0 + sum of each parameter's interpolated offsets.
    for (const Blendshape& b : part.blendshapes) {
      const auto [k, t] = locate(b.at, values[b.param]);
      const auto& o0 = b.offsets[k];
      if (b.at.size() == 1) continue;
      const auto& o1 = b.offsets[k + 1];
      for (std::size_t i = 0; i < n; ++i) pts[i] = pts[i] + o0[i] + (o1[i] - o0[i]) * t;
    }

    // 2. View keys over yaw and pitch, each relative to the rest view.
    const ViewKey vy = view_at(part.yaw_keys, yaw_deg, n);
    const ViewKey vp = view_at(part.pitch_keys, pitch_deg, n);
    const Vec2 view_scale{vy.scale.x * vp.scale.x, vy.scale.y * vp.scale.y};
    const Vec2 view_offset = vy.offset + vp.offset;
    for (std::size_t i = 0; i < n; ++i) {
      Vec2 p = pts[i];
      if (!vy.shape.empty()) p = p + vy.shape[i];
      if (!vp.shape.empty()) p = p + vp.shape[i];
      pts[i] = Vec2{p.x * view_scale.x, p.y * view_scale.y} + view_offset;
    }

    // 3. The 2.5D pose, to pixels.
    visible_[index] = true;
    double fx = 1, fy = 1;
    if (part.decal) {
      const double theta = std::atan2(part.anchor.x, part.anchor.z);
      const double beta = std::atan2(part.anchor.y, part.anchor.z);
      const double facing_x = std::cos(theta) * pose.cos_yaw + std::sin(theta) * pose.sin_yaw;
      const double facing_y = std::cos(beta) * pose.cos_pitch - std::sin(beta) * pose.sin_pitch;
      if (facing_x <= 0.05 || facing_y <= 0.05) visible_[index] = false;  // turned away
      fx = std::clamp(facing_x / std::cos(theta), 0.2, 1.3);
      fy = std::clamp(facing_y / std::cos(beta), 0.2, 1.3);
    }
    const Vec3 rotated = pose.rotate(part.anchor);
    const Vec2 anchor2{part.anchor.x, part.anchor.y};
    for (Vec2& p : pts) {
      switch (part.attachment) {
        case Attachment::kBody:
          p = to_pixels(anchor2 + p, false);
          break;
        case Attachment::kRigid:
          p = to_pixels({rotated.x + p.x * fx, rotated.y + p.y * fy}, true);
          break;
        case Attachment::kSurface:
          p = to_pixels(surface_warp(anchor2 + p), true);
          break;
      }
    }
    depth_key_[index] =
        (part.attachment == Attachment::kBody ? part.anchor.z : rotated.z) + vy.depth + vp.depth;
    opacity_[index] = static_cast<float>(std::clamp(scalar_at(part.opacity, values), 0.0, 1.0));
    if (opacity_[index] <= 0) visible_[index] = false;
  }
  order_.resize(rig_.parts.size());
  std::iota(order_.begin(), order_.end(), 0);
  std::stable_sort(order_.begin(), order_.end(),
                   [&](int a, int b) { return depth_key_[a] < depth_key_[b]; });
}

std::vector<std::string> SceneBuilder::draw_order(const RigParams& params) {
  pose_all(params);
  std::vector<std::string> names;
  for (int i : order_) names.push_back(rig_.parts[i].name);
  return names;
}

std::vector<Vec2> SceneBuilder::posed_outline(const std::string& name) const {
  const int i = rig_.part_index(name);
  if (i < 0 || !visible_[i]) return {};
  return posed_[i];
}

std::span<const Vertex> SceneBuilder::build(const RigParams& params) {
  pose_all(params);
  mesh_.clear();
  const double scale = layout_.px_per_unit;
  const std::size_t count = order_.size();
  // A clip target's stroke goes over the parts cut to it, hiding their hard
  // cut edge: find, per target, the last of its clipped parts in the order.
  std::vector<int> stroke_after(count, -1);  // by part index: draw its stroke after this part
  std::vector<std::size_t> position(count);
  for (std::size_t pos = 0; pos < count; ++pos) position[order_[pos]] = pos;
  for (std::size_t pos = 0; pos < count; ++pos) {
    const int i = order_[pos];
    const int target = rig_.parts[i].clip;
    if (target >= 0 && visible_[i] && position[target] < pos) stroke_after[target] = i;
  }
  std::vector<std::vector<int>> deferred(count);
  for (std::size_t t = 0; t < count; ++t) {
    if (stroke_after[t] >= 0) deferred[stroke_after[t]].push_back(static_cast<int>(t));
  }
  auto draw_stroke = [&](int i) {
    const Part& part = rig_.parts[i];
    if (!part.stroke || !visible_[i]) return;
    const Stroke& s = *part.stroke;
    Rgba colour = s.colour;
    colour.a *= opacity_[i];
    mesh_.stroke(std::span<const Vec2>(posed_[i]).subspan(s.from, s.to - s.from), s.closed,
                 s.width * scale, colour);
  };
  ClipRegion clip;
  for (int i : order_) {
    const Part& part = rig_.parts[i];
    if (visible_[i]) {
      const bool clipped = part.clip >= 0;
      if (clipped) {
        const Part& target = rig_.parts[part.clip];
        clip = ClipRegion{posed_[part.clip], target.triangles,
                          target.convex && convex_outline(posed_[part.clip])};
        // A hidden target hides what it clips.
        if (!visible_[part.clip]) clip.outline = {};
        mesh_.set_clip(&clip);
      }
      if (part.filled)
        mesh_.fill(posed_[i], part.triangles, part.aa_edges, part.colours, opacity_[i],
                   !part.stroke || !part.stroke->closed);
      const bool defer = stroke_after[i] >= 0;
      if (!defer) draw_stroke(i);
      if (clipped) mesh_.set_clip(nullptr);
    }
    for (int target : deferred[i]) draw_stroke(target);
  }
  return mesh_.vertices();
}

}  // namespace toonface::avatar
