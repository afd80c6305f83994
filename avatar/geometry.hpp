// CPU tessellation of 2D vector shapes into coloured triangles.
//
// Why on the CPU: llvmpipe charges ~0.2 ms per draw call, so the whole frame
// goes to the GPU as one triangle list with per-vertex colour. Anti-aliasing
// is analytic: each vertex carries its signed distances (px) to up to three
// outline edges, the fragment shader turns them into coverage, and outlines
// grow by half a pixel so the partly covered pixels outside get drawn. That
// costs no extra triangles, unlike feather strips.
#pragma once

#include <array>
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

// Edge distance that means "no edge near": coverage 1.
inline constexpr float kFarEdgePx = 64.0f;

// One vertex as the GPU reads it: position in pixels (top-down), a
// premultiplied colour (blending is ONE, ONE_MINUS_SRC_ALPHA, so a
// transparent background stays correct at soft edges) and the signed
// distances to up to three edges, > 0 inside. The shader's coverage is
// clamp(sum(clamp(d + 0.5, 0, 1)) - 2, 0, 1): a box filter per edge.
struct Vertex {
  float x_px;
  float y_px;
  std::uint8_t rgba[4];
  float edge_px[3];
};
static_assert(sizeof(Vertex) == 24);

// Twice the signed area; > 0 for counter-clockwise in a y-up frame.
double signed_area2(std::span<const Vec2> polygon);

// Triangulates a simple polygon (either winding, no holes) by ear clipping.
// Guarantees: indices into `polygon`, 3 per triangle, n-2 triangles for a
// simple polygon; degenerate (collinear) input yields fewer or none.
std::vector<int> triangulate_ear_clip(std::span<const Vec2> polygon);

// A filled region in pixels that later triangles are cut to (an iris inside
// its eye white). The spans must outlive its use in MeshBuilder.
struct ClipRegion {
  std::span<const Vec2> outline;
  std::span<const int> triangles;  // into outline, 3 per triangle
  bool convex = false;             // of the outline as posed now
};

// Appends triangles to a frame's vertex list. Coordinates are pixels.
// Not thread-safe; reuse one per renderer so the buffer is not reallocated.
class MeshBuilder {
 public:
  explicit MeshBuilder(bool antialias) : antialias_(antialias) {}

  void clear() { vertices_.clear(); }
  const std::vector<Vertex>& vertices() const { return vertices_; }

  // Later fills and strokes are cut to `clip` (nullptr: not cut). The cut
  // edge is hard: it is meant to lie under the clip target's stroke.
  void set_clip(const ClipRegion* clip);

  // Fills `triangles` (3 indices into outline each) of a closed outline,
  // colours per outline vertex (straight alpha) times opacity. With
  // soft_edges (and antialiasing on) the outline edges listed per triangle
  // in aa_edges (edge i runs from vertex i to i + 1) get analytic coverage;
  // skip it when a stroke covers the edge anyway.
  void fill(std::span<const Vec2> outline, std::span<const int> triangles,
            std::span<const std::array<int, 3>> aa_edges, std::span<const Rgba> colours,
            float opacity, bool soft_edges);

  // A ribbon of width_px centred on the outline (closed) or polyline (open,
  // with square caps); lines thinner than a pixel fade rather than widen.
  void stroke(std::span<const Vec2> points, bool closed, double width_px, Rgba colour);

 private:
  struct Corner {
    Vec2 p;
    std::array<float, 4> rgba;  // premultiplied
    std::array<float, 3> d;
  };
  void emit(const Corner& a, const Corner& b, const Corner& c);
  void push(const Corner& c);

  bool antialias_;
  std::vector<Vertex> vertices_;
  std::vector<Vec2> scratch_offsets_;
  std::vector<Vec2> scratch_points_;
  const ClipRegion* clip_ = nullptr;
  double clip_sign_ = 1;
  Vec2 clip_min_, clip_max_;
};

}  // namespace toonface::avatar
