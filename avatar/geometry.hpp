// CPU tessellation of 2D vector shapes into coloured triangles.
//
// Why on the CPU: llvmpipe charges ~0.2 ms per draw call, so the whole frame
// goes to the GPU as one triangle list with per-vertex colour; fills, strokes
// and the 1 px anti-aliasing feathers are all plain triangles in it.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace toonface::avatar {

struct Vec2 {
  double x = 0;
  double y = 0;
};

inline Vec2 operator+(Vec2 a, Vec2 b) {
  return {a.x + b.x, a.y + b.y};
}
inline Vec2 operator-(Vec2 a, Vec2 b) {
  return {a.x - b.x, a.y - b.y};
}
inline Vec2 operator*(Vec2 a, double s) {
  return {a.x * s, a.y * s};
}

// Straight (not premultiplied) colour, each channel 0..1.
struct Rgba {
  float r = 0;
  float g = 0;
  float b = 0;
  float a = 1;
};

// Rgba from 0..255 channels and a 0..1 alpha.
constexpr Rgba rgb255(int r, int g, int b, float a = 1.0f) {
  return {static_cast<float>(r) / 255.0f, static_cast<float>(g) / 255.0f,
          static_cast<float>(b) / 255.0f, a};
}

// One vertex as the GPU reads it: position in pixels (top-down) and a
// premultiplied colour, so blending is ONE, ONE_MINUS_SRC_ALPHA and a
// transparent background stays correct at feathered edges.
struct Vertex {
  float x_px;
  float y_px;
  std::uint8_t rgba[4];
};
static_assert(sizeof(Vertex) == 12);

// Twice the signed area; > 0 for counter-clockwise in a y-up frame.
double signed_area2(std::span<const Vec2> polygon);

// Triangulates a simple polygon (either winding, no holes) by ear clipping.
// Guarantees: indices into `polygon`, 3 per triangle, n-2 triangles for a
// simple polygon; degenerate (collinear) input yields fewer or none.
std::vector<int> triangulate_ear_clip(std::span<const Vec2> polygon);

// How a closed outline is cut into triangles.
enum class Triangulation {
  kFan,      // convex outline: a fan from the first vertex
  kBand,     // first half an x-monotone upper curve left->right, second half
             // the lower curve right->left, equal counts: a ladder of quads
  kEarClip,  // any simple polygon (slower: O(n^2) per frame)
};

// Appends triangles to a frame's vertex list. Coordinates are pixels.
// Not thread-safe; reuse one per renderer so the buffer is not reallocated.
class MeshBuilder {
 public:
  // feather_px: width of the outer ramp to alpha 0 (0 disables the AA).
  explicit MeshBuilder(double feather_px) : feather_px_(feather_px) {}

  void clear() { vertices_.clear(); }
  const std::vector<Vertex>& vertices() const { return vertices_; }

  // Fills a closed outline. With `feather` the edge gets an outward ramp
  // (skip it when a stroke will cover the edge anyway).
  void fill(std::span<const Vec2> outline, Triangulation how, Rgba colour, bool feather);

  // A ribbon of width_px centred on the outline (closed) or polyline (open,
  // with square caps), feathered on both sides.
  void stroke(std::span<const Vec2> points, bool closed, double width_px, Rgba colour);

 private:
  void triangle(Vec2 a, Rgba ca, Vec2 b, Rgba cb, Vec2 c, Rgba cc);
  void quad(Vec2 a0, Vec2 a1, Rgba ca, Vec2 b0, Vec2 b1, Rgba cb);

  double feather_px_;
  std::vector<Vertex> vertices_;
  std::vector<int> scratch_indices_;
  std::vector<Vec2> scratch_offsets_;
};

}  // namespace toonface::avatar
