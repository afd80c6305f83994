#include "avatar/geometry.hpp"

#include <algorithm>
#include <cmath>

#include "common/check.hpp"

namespace toonface::avatar {
namespace {

// How far outlines grow so the pixels they partly cover are rasterised.
constexpr double kPadPx = 0.5;

double cross(Vec2 a, Vec2 b) {
  return a.x * b.y - a.y * b.x;
}
double dot(Vec2 a, Vec2 b) {
  return a.x * b.x + a.y * b.y;
}
double length(Vec2 a) {
  return std::sqrt(dot(a, a));
}

std::uint8_t to_byte(float v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
}

std::array<float, 4> premultiplied(Rgba c) {
  return {c.r * c.a, c.g * c.a, c.b * c.a, c.a};
}

bool point_in_triangle(Vec2 p, Vec2 a, Vec2 b, Vec2 c) {
  const double d1 = cross(b - a, p - a);
  const double d2 = cross(c - b, p - b);
  const double d3 = cross(a - c, p - c);
  const bool has_neg = d1 < 0 || d2 < 0 || d3 < 0;
  const bool has_pos = d1 > 0 || d2 > 0 || d3 > 0;
  return !(has_neg && has_pos);
}

// Per-vertex outward offsets (length >= 1, miter-scaled, limited) so a
// ribbon keeps its width around corners. For a fold-back (a zero-area band
// such as a closed mouth) the offset runs along the incoming edge, which
// makes a cap at the fold.
// Writes into `offsets_out` rather than returning a vector: the callers pass
// the rasteriser's scratch buffers, reused for every stroke and fill of every
// frame, so the render path does not allocate per stroke.
void compute_offsets(std::span<const Vec2> pts, bool closed, std::vector<Vec2>& offsets_out) {
  const std::size_t n = pts.size();
  offsets_out.assign(n, Vec2{});
  if (n < 2) return;
  const double orientation = closed && signed_area2(pts) < 0 ? -1.0 : 1.0;
  auto edge_dir = [&](std::size_t i) {  // unit direction of edge i -> i+1
    const Vec2 d = pts[(i + 1) % n] - pts[i];
    const double len = length(d);
    return len > 1e-12 ? d * (1.0 / len) : Vec2{1, 0};
  };
  auto right_normal = [&](Vec2 d) { return Vec2{d.y, -d.x} * orientation; };
  constexpr double kMiterLimit = 2.5;
  for (std::size_t i = 0; i < n; ++i) {
    const bool first = i == 0;
    const bool last = i + 1 == n;
    if (!closed && (first || last)) {
      const Vec2 d = edge_dir(first ? 0 : n - 2);
      offsets_out[i] = right_normal(d);
      continue;
    }
    const Vec2 d_in = edge_dir((i + n - 1) % n);
    const Vec2 d_out = edge_dir(i);
    const Vec2 n_in = right_normal(d_in);
    const Vec2 n_out = right_normal(d_out);
    const Vec2 sum = n_in + n_out;
    const double sum_len = length(sum);
    if (sum_len < 1e-3) {
      offsets_out[i] = d_in;
      continue;
    }
    const Vec2 m = sum * (1.0 / sum_len);
    const double scale = std::min(kMiterLimit, 1.0 / std::max(1e-3, dot(m, n_in)));
    offsets_out[i] = m * scale;
  }
}

// A point of a clipped triangle with its barycentric weights in the
// original triangle (every vertex attribute is affine, so this is exact).
struct ClipPoint {
  Vec2 p;
  double w[3];
};

// Keeps the part of `poly` on the inner side of the line a -> b, using `out`
// as the second buffer (swapped in): both are the caller's, reused for every
// triangle of a fill, for the same reason as compute_offsets().
void clip_against(std::vector<ClipPoint>& poly, std::vector<ClipPoint>& out, Vec2 a, Vec2 b,
                  double sign) {
  out.clear();
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const ClipPoint& p = poly[i];
    const ClipPoint& q = poly[(i + 1) % n];
    const double dp = cross(b - a, p.p - a) * sign;
    const double dq = cross(b - a, q.p - a) * sign;
    if (dp >= 0) out.push_back(p);
    if ((dp >= 0) != (dq >= 0)) {
      const double t = dp / (dp - dq);
      ClipPoint m;
      m.p = p.p + (q.p - p.p) * t;
      for (int k = 0; k < 3; ++k) m.w[k] = p.w[k] + (q.w[k] - p.w[k]) * t;
      out.push_back(m);
    }
  }
  poly.swap(out);
}

}  // namespace

double signed_area2(std::span<const Vec2> polygon) {
  double area = 0;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) area += cross(polygon[i], polygon[(i + 1) % n]);
  return area;
}

std::vector<int> triangulate_ear_clip(std::span<const Vec2> polygon) {
  std::vector<int> result;
  const int n = static_cast<int>(polygon.size());
  if (n < 3) return result;
  std::vector<int> remaining(n);
  for (int i = 0; i < n; ++i) remaining[i] = i;
  const double orientation = signed_area2(polygon) >= 0 ? 1.0 : -1.0;
  result.reserve(static_cast<std::size_t>(3 * (n - 2)));
  int misses = 0;
  int i = 0;
  while (remaining.size() > 3) {
    const int m = static_cast<int>(remaining.size());
    const int ip = remaining[(i + m - 1) % m];
    const int ic = remaining[i % m];
    const int in = remaining[(i + 1) % m];
    const Vec2 a = polygon[ip], b = polygon[ic], c = polygon[in];
    bool ear = cross(b - a, c - b) * orientation > 0;
    for (int k = 0; ear && k < m; ++k) {
      const int iv = remaining[k];
      if (iv == ip || iv == ic || iv == in) continue;
      if (point_in_triangle(polygon[iv], a, b, c)) ear = false;
    }
    // A pass without an ear means degenerate input: clip anyway so the loop
    // ends; the output is then best-effort.
    if (ear || misses > m) {
      result.insert(result.end(), {ip, ic, in});
      remaining.erase(remaining.begin() + (i % m));
      misses = 0;
      if (i >= static_cast<int>(remaining.size())) i = 0;
    } else {
      ++misses;
      i = (i + 1) % m;
    }
  }
  result.insert(result.end(), {remaining[0], remaining[1], remaining[2]});
  return result;
}

void MeshBuilder::set_clip(const ClipRegion* clip) {
  clip_ = clip;
  if (clip == nullptr || clip->outline.empty()) return;
  clip_sign_ = signed_area2(clip->outline) >= 0 ? 1.0 : -1.0;
  clip_min_ = clip_max_ = clip->outline[0];
  for (Vec2 p : clip->outline) {
    clip_min_ = {std::min(clip_min_.x, p.x), std::min(clip_min_.y, p.y)};
    clip_max_ = {std::max(clip_max_.x, p.x), std::max(clip_max_.y, p.y)};
  }
}

void MeshBuilder::push(const Corner& c) {
  vertices_.push_back(
      {static_cast<float>(c.p.x),
       static_cast<float>(c.p.y),
       {to_byte(c.rgba[0]), to_byte(c.rgba[1]), to_byte(c.rgba[2]), to_byte(c.rgba[3])},
       {c.d[0], c.d[1], c.d[2]}});
}

void MeshBuilder::emit(const Corner& a, const Corner& b, const Corner& c) {
  if (clip_ == nullptr) {
    push(a);
    push(b);
    push(c);
    return;
  }
  if (clip_->outline.size() < 3) return;
  const double min_x = std::min({a.p.x, b.p.x, c.p.x}), max_x = std::max({a.p.x, b.p.x, c.p.x});
  const double min_y = std::min({a.p.y, b.p.y, c.p.y}), max_y = std::max({a.p.y, b.p.y, c.p.y});
  if (max_x < clip_min_.x || min_x > clip_max_.x || max_y < clip_min_.y || min_y > clip_max_.y)
    return;
  const Corner* corners[3] = {&a, &b, &c};
  auto emit_polygon = [&](const std::vector<ClipPoint>& poly) {
    auto corner_of = [&](const ClipPoint& q) {
      Corner out{q.p, {}, {}};
      for (int k = 0; k < 4; ++k)
        out.rgba[k] =
            static_cast<float>(q.w[0] * a.rgba[k] + q.w[1] * b.rgba[k] + q.w[2] * c.rgba[k]);
      for (int k = 0; k < 3; ++k)
        out.d[k] = static_cast<float>(q.w[0] * a.d[k] + q.w[1] * b.d[k] + q.w[2] * c.d[k]);
      return out;
    };
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
      push(corner_of(poly[0]));
      push(corner_of(poly[k]));
      push(corner_of(poly[k + 1]));
    }
  };
  std::vector<ClipPoint> poly, tmp;
  auto start = [&] { poly = {{a.p, {1, 0, 0}}, {b.p, {0, 1, 0}}, {c.p, {0, 0, 1}}}; };
  const auto& outline = clip_->outline;
  const std::size_t n = outline.size();
  if (clip_->convex) {
    bool all_inside = true;
    for (const Corner* k : corners) {
      for (std::size_t i = 0; i < n && all_inside; ++i) {
        if (cross(outline[(i + 1) % n] - outline[i], k->p - outline[i]) * clip_sign_ < 0)
          all_inside = false;
      }
    }
    if (all_inside) {
      push(a);
      push(b);
      push(c);
      return;
    }
    start();
    for (std::size_t i = 0; i < n && !poly.empty(); ++i)
      clip_against(poly, tmp, outline[i], outline[(i + 1) % n], clip_sign_);
    emit_polygon(poly);
    return;
  }
  const auto& tris = clip_->triangles;
  for (std::size_t t = 0; t + 2 < tris.size(); t += 3) {
    const Vec2 p0 = outline[tris[t]], p1 = outline[tris[t + 1]], p2 = outline[tris[t + 2]];
    if (std::max({p0.x, p1.x, p2.x}) < min_x || std::min({p0.x, p1.x, p2.x}) > max_x ||
        std::max({p0.y, p1.y, p2.y}) < min_y || std::min({p0.y, p1.y, p2.y}) > max_y)
      continue;
    const Vec2 tri[3] = {p0, p1, p2};
    const double area = signed_area2(tri);
    if (std::abs(area) < 1e-9) continue;
    const double sign = area > 0 ? 1.0 : -1.0;
    start();
    clip_against(poly, tmp, p0, p1, sign);
    if (!poly.empty()) clip_against(poly, tmp, p1, p2, sign);
    if (!poly.empty()) clip_against(poly, tmp, p2, p0, sign);
    emit_polygon(poly);
  }
}

void MeshBuilder::fill(std::span<const Vec2> outline, std::span<const int> triangles,
                       std::span<const std::array<int, 3>> aa_edges, std::span<const Rgba> colours,
                       float opacity, bool soft_edges) {
  const std::size_t n = outline.size();
  if (n < 3 || opacity <= 0) return;
  TOONFACE_CHECK(colours.size() == n, "fill needs one colour per outline vertex");
  TOONFACE_CHECK(aa_edges.size() * 3 == triangles.size(), "fill needs aa edges per triangle");
  const bool soft = soft_edges && antialias_;
  scratch_points_.assign(outline.begin(), outline.end());
  if (soft) {
    compute_offsets(outline, true, scratch_offsets_);
    for (std::size_t i = 0; i < n; ++i)
      scratch_points_[i] = outline[i] + scratch_offsets_[i] * kPadPx;
  }
  for (std::size_t k = 0; k + 2 < triangles.size(); k += 3) {
    const int idx[3] = {triangles[k], triangles[k + 1], triangles[k + 2]};
    const Vec2 tri[3] = {outline[idx[0]], outline[idx[1]], outline[idx[2]]};
    if (std::abs(signed_area2(tri)) < 1e-4) continue;  // e.g. a closed mouth's interior
    const Vec2 centroid = (tri[0] + tri[1] + tri[2]) * (1.0 / 3.0);
    Corner corner[3];
    for (int v = 0; v < 3; ++v) {
      Rgba c = colours[idx[v]];
      c.a *= opacity;
      corner[v] = {scratch_points_[idx[v]], premultiplied(c), {kFarEdgePx, kFarEdgePx, kFarEdgePx}};
    }
    if (soft) {
      for (int s = 0; s < 3; ++s) {
        const int e = aa_edges[k / 3][s];
        if (e < 0) continue;
        const Vec2 p = outline[e], q = outline[(e + 1) % n];
        const Vec2 along = q - p;
        const double len = length(along);
        if (len < 1e-9) continue;
        Vec2 normal{-along.y / len, along.x / len};
        if (dot(centroid - p, normal) < 0) normal = normal * -1.0;
        for (int v = 0; v < 3; ++v)
          corner[v].d[s] =
              static_cast<float>(std::min<double>(kFarEdgePx, dot(corner[v].p - p, normal)));
      }
    }
    emit(corner[0], corner[1], corner[2]);
  }
}

void MeshBuilder::stroke(std::span<const Vec2> points, bool closed, double width_px, Rgba colour) {
  if (points.size() < 2 || width_px <= 0 || colour.a <= 0) return;
  // One segment has two caps but a vertex has three distance slots: split it.
  std::vector<Vec2> split;
  if (!closed && points.size() == 2) {
    split = {points[0], (points[0] + points[1]) * 0.5, points[1]};
    points = split;
  }
  const std::size_t n = points.size();
  compute_offsets(points, closed, scratch_offsets_);
  const double half = width_px / 2;
  const double pad = antialias_ ? kPadPx : 0.0;
  const double outer = half + pad;
  const auto rgba = premultiplied(colour);
  auto clamp_d = [](double d) { return static_cast<float>(std::min<double>(kFarEdgePx, d)); };
  const std::size_t segments = closed ? n : n - 1;
  for (std::size_t s = 0; s < segments; ++s) {
    const std::size_t i = s, j = (s + 1) % n;
    Vec2 pi = points[i], pj = points[j];
    const Vec2 along = pj - pi;
    const double len = length(along);
    if (len < 1e-9) continue;
    const Vec2 t = along * (1.0 / len);
    const Vec2 normal{-t.y, t.x};
    // Square caps reach half the width (plus the pad) past an open end.
    const bool cap_i = !closed && i == 0, cap_j = !closed && j == n - 1;
    const Vec2 end_i = points[i], end_j = points[j];
    if (cap_i) pi = pi - t * outer;
    if (cap_j) pj = pj + t * outer;
    const Vec2 oi = scratch_offsets_[i], oj = scratch_offsets_[j];
    const Vec2 quad[4] = {pi + oi * outer, pj + oj * outer, pj - oj * outer, pi - oi * outer};
    Corner c[4];
    for (int v = 0; v < 4; ++v) {
      const Vec2 p = quad[v];
      c[v] = {p, rgba, {kFarEdgePx, kFarEdgePx, kFarEdgePx}};
      if (!antialias_) continue;
      const double across = dot(p - points[i], normal);
      c[v].d[0] = clamp_d(half - across);
      c[v].d[1] = clamp_d(half + across);
      if (cap_i) c[v].d[2] = clamp_d(half + dot(p - end_i, t));
      if (cap_j) c[v].d[2] = clamp_d(half - dot(p - end_j, t));
    }
    emit(c[0], c[1], c[2]);
    emit(c[0], c[2], c[3]);
  }
}

}  // namespace toonface::avatar
