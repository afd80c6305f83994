#include "avatar/geometry.hpp"

#include <algorithm>
#include <cmath>

#include "common/check.hpp"

namespace toonface::avatar {
namespace {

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

Rgba transparent_of(Rgba c) {
  return {c.r, c.g, c.b, 0.0f};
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

void MeshBuilder::triangle(Vec2 a, Rgba ca, Vec2 b, Rgba cb, Vec2 c, Rgba cc) {
  auto push = [&](Vec2 p, Rgba col) {
    vertices_.push_back(
        {static_cast<float>(p.x),
         static_cast<float>(p.y),
         {to_byte(col.r * col.a), to_byte(col.g * col.a), to_byte(col.b * col.a), to_byte(col.a)}});
  };
  push(a, ca);
  push(b, cb);
  push(c, cc);
}

// Quad a0-a1 (colour ca) to b0-b1 (colour cb), as two triangles.
void MeshBuilder::quad(Vec2 a0, Vec2 a1, Rgba ca, Vec2 b0, Vec2 b1, Rgba cb) {
  triangle(a0, ca, a1, ca, b1, cb);
  triangle(a0, ca, b1, cb, b0, cb);
}

void MeshBuilder::fill(std::span<const Vec2> outline, Triangulation how, Rgba colour,
                       bool feather) {
  const std::size_t n = outline.size();
  if (n < 3 || colour.a <= 0) return;
  switch (how) {
    case Triangulation::kFan:
      for (std::size_t i = 1; i + 1 < n; ++i)
        triangle(outline[0], colour, outline[i], colour, outline[i + 1], colour);
      break;
    case Triangulation::kBand: {
      TOONFACE_CHECK(n % 2 == 0, "band outline needs an even vertex count");
      const std::size_t half = n / 2;
      for (std::size_t j = 0; j + 1 < half; ++j) {
        const Vec2 u0 = outline[j], u1 = outline[j + 1];
        const Vec2 l0 = outline[n - 1 - j], l1 = outline[n - 2 - j];
        quad(u0, u1, colour, l0, l1, colour);
      }
      break;
    }
    case Triangulation::kEarClip: {
      scratch_indices_ = triangulate_ear_clip(outline);
      for (std::size_t k = 0; k + 2 < scratch_indices_.size(); k += 3)
        triangle(outline[scratch_indices_[k]], colour, outline[scratch_indices_[k + 1]], colour,
                 outline[scratch_indices_[k + 2]], colour);
      break;
    }
  }
  if (!feather || feather_px_ <= 0) return;
  compute_offsets(outline, true, scratch_offsets_);
  const Rgba clear = transparent_of(colour);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    quad(outline[i], outline[j], colour, outline[i] + scratch_offsets_[i] * feather_px_,
         outline[j] + scratch_offsets_[j] * feather_px_, clear);
  }
}

void MeshBuilder::stroke(std::span<const Vec2> points, bool closed, double width_px, Rgba colour) {
  const std::size_t n = points.size();
  if (n < 2 || width_px <= 0 || colour.a <= 0) return;
  compute_offsets(points, closed, scratch_offsets_);
  // The two feather ramps add about one feather width of coverage, so the
  // opaque core is that much narrower; a line thinner than that fades
  // instead of staying a full pixel wide (tiny frames would turn to ink).
  const double visible_px = std::max(width_px, feather_px_);
  if (feather_px_ > 0 && width_px < feather_px_)
    colour.a *= static_cast<float>(width_px / feather_px_);
  const double half = std::max(0.0, visible_px - feather_px_) / 2;
  const double outer = half + feather_px_;
  const Rgba clear = transparent_of(colour);
  // Square caps: open ends extend by half the width along the tangent.
  auto point_at = [&](std::size_t i) {
    if (closed || (i != 0 && i + 1 != n)) return points[i];
    const Vec2 d = i == 0 ? points[0] - points[1] : points[n - 1] - points[n - 2];
    const double len = length(d);
    return len > 1e-12 ? points[i] + d * (half / len) : points[i];
  };
  const std::size_t segments = closed ? n : n - 1;
  for (std::size_t s = 0; s < segments; ++s) {
    const std::size_t i = s;
    const std::size_t j = (s + 1) % n;
    const Vec2 pi = point_at(i), pj = point_at(j);
    const Vec2 oi = scratch_offsets_[i], oj = scratch_offsets_[j];
    quad(pi + oi * half, pj + oj * half, colour, pi - oi * half, pj - oj * half, colour);
    if (feather_px_ > 0) {
      quad(pi + oi * half, pj + oj * half, colour, pi + oi * outer, pj + oj * outer, clear);
      quad(pi - oi * half, pj - oj * half, colour, pi - oi * outer, pj - oj * outer, clear);
    }
  }
}

}  // namespace toonface::avatar
