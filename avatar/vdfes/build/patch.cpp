#include "avatar/vdfes/build/patch.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/ModifiedButterFlyT.hh>
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "avatar/vdfes/build/sketch.hpp"
#include "common/check.hpp"

namespace toonface::vdfes {
namespace {

struct Traits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
};
using OMesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;

// A closed polyline parameterised by arc length: s in [0, 1).
class LoopCurve {
 public:
  explicit LoopCurve(const std::vector<Eigen::Vector3d>& points) : points_(points) {
    at_.push_back(0);
    for (std::size_t i = 0; i < points_.size(); ++i)
      at_.push_back(at_.back() + (points_[(i + 1) % points_.size()] - points_[i]).norm());
  }
  double length() const { return at_.back(); }
  Eigen::Vector3d operator()(double s) const {
    s -= std::floor(s);
    const double target = s * length();
    const auto it = std::upper_bound(at_.begin(), at_.end(), target);
    const std::size_t i = std::min<std::size_t>(
        static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, it - at_.begin() - 1)),
        points_.size() - 1);
    const double seg = at_[i + 1] - at_[i];
    const double t = seg > 0 ? (target - at_[i]) / seg : 0;
    return points_[i] + t * (points_[(i + 1) % points_.size()] - points_[i]);
  }

 private:
  std::vector<Eigen::Vector3d> points_;
  std::vector<double> at_;  // arc length at each point, then the total
};

double cross2(const Point2& o, const Point2& a, const Point2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// Inside or on an edge: an ear with another vertex on its new edge (points
// of a straight stretch of the loop) would leave a degenerate triangle.
bool inside_triangle(const Point2& p, const Point2& a, const Point2& b, const Point2& c) {
  constexpr double kOn = -1e-12;
  return cross2(a, b, p) >= kOn && cross2(b, c, p) >= kOn && cross2(c, a, p) >= kOn;
}

// Ear clipping of a counter-clockwise simple polygon.
std::vector<std::array<int, 3>> ear_clip(const std::vector<Point2>& q) {
  std::vector<int> left(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) left[i] = static_cast<int>(i);
  std::vector<std::array<int, 3>> out;
  while (left.size() > 3) {
    bool clipped = false;
    for (std::size_t k = 0; k < left.size(); ++k) {
      const int a = left[(k + left.size() - 1) % left.size()], b = left[k],
                c = left[(k + 1) % left.size()];
      const Point2 &pa = q[static_cast<std::size_t>(a)], &pb = q[static_cast<std::size_t>(b)],
                   &pc = q[static_cast<std::size_t>(c)];
      if (cross2(pa, pb, pc) <= 1e-12) continue;  // reflex or flat
      bool empty = true;
      for (int other : left)
        if (other != a && other != b && other != c &&
            inside_triangle(q[static_cast<std::size_t>(other)], pa, pb, pc))
          empty = false;
      if (!empty) continue;
      out.push_back({a, b, c});
      left.erase(left.begin() + static_cast<std::ptrdiff_t>(k));
      clipped = true;
      break;
    }
    if (!clipped) break;  // numerically degenerate: what is left is dropped
  }
  if (left.size() == 3) out.push_back({left[0], left[1], left[2]});
  return out;
}

// Lawson's flips to the Delaunay triangulation of the same polygon.
void delaunay_flips(const std::vector<Point2>& q, std::vector<std::array<int, 3>>& tris) {
  const auto in_circle = [&](int a, int b, int c, int d) {
    const Point2 &pa = q[static_cast<std::size_t>(a)], &pb = q[static_cast<std::size_t>(b)],
                 &pc = q[static_cast<std::size_t>(c)], &pd = q[static_cast<std::size_t>(d)];
    const double ax = pa.x - pd.x, ay = pa.y - pd.y, bx = pb.x - pd.x, by = pb.y - pd.y,
                 cx = pc.x - pd.x, cy = pc.y - pd.y;
    return (ax * ax + ay * ay) * (bx * cy - cx * by) - (bx * bx + by * by) * (ax * cy - cx * ay) +
               (cx * cx + cy * cy) * (ax * by - bx * ay) >
           1e-12;
  };
  // Each round flips one edge (the edge map is rebuilt after it); a
  // Delaunay triangulation is reached in O(n^2) flips at most.
  const int rounds = 4 * static_cast<int>(tris.size() * tris.size()) + 16;
  for (int round = 0; round < rounds; ++round) {
    bool flipped = false;
    std::map<std::pair<int, int>, std::pair<int, int>> edge_tri;  // directed edge -> (tri, corner)
    for (std::size_t t = 0; t < tris.size(); ++t)
      for (int k = 0; k < 3; ++k)
        edge_tri[{tris[t][static_cast<std::size_t>(k)],
                  tris[t][static_cast<std::size_t>((k + 1) % 3)]}] = {static_cast<int>(t),
                                                                      (k + 2) % 3};
    for (const auto& [edge, first] : edge_tri) {
      const auto other = edge_tri.find({edge.second, edge.first});
      if (other == edge_tri.end() || edge.first > edge.second) continue;
      const auto& t1 = tris[static_cast<std::size_t>(first.first)];
      const auto& t2 = tris[static_cast<std::size_t>(other->second.first)];
      const int c = t1[static_cast<std::size_t>(first.second)];
      const int d = t2[static_cast<std::size_t>(other->second.second)];
      if (!in_circle(edge.first, edge.second, c, d)) continue;
      // The flipped pair (c, d) must keep both triangles counter-clockwise.
      const Point2 &pa = q[static_cast<std::size_t>(edge.first)],
                   &pb = q[static_cast<std::size_t>(edge.second)],
                   &pc = q[static_cast<std::size_t>(c)], &pd = q[static_cast<std::size_t>(d)];
      if (cross2(pc, pa, pd) <= 1e-12 || cross2(pd, pb, pc) <= 1e-12) continue;
      tris[static_cast<std::size_t>(first.first)] = {c, edge.first, d};
      tris[static_cast<std::size_t>(other->second.first)] = {d, edge.second, c};
      flipped = true;
      break;  // the edge map is stale
    }
    if (!flipped) return;
  }
}

// A triangulation in the loop's plane, counter-clockwise: each point's curve
// parameter when it is on the boundary, -1 inside.
struct PlaneMesh {
  std::vector<Point2> q;
  std::vector<double> s;
  std::vector<std::array<int, 3>> tris;
};

double angle_at(const Point2& a, const Point2& b, const Point2& c) {  // at a
  const double ux = b.x - a.x, uy = b.y - a.y, vx = c.x - a.x, vy = c.y - a.y;
  return std::atan2(std::abs(ux * vy - uy * vx), ux * vx + uy * vy) * 180 / std::numbers::pi;
}

// The boundary, as the directed edges a -> b with the interior on the left.
std::map<int, int> boundary_next(const PlaneMesh& pm) {
  std::set<std::pair<int, int>> directed;
  for (const auto& t : pm.tris)
    for (std::size_t k = 0; k < 3; ++k) directed.insert({t[k], t[(k + 1) % 3]});
  std::map<int, int> next;
  for (const auto& [a, b] : directed)
    if (!directed.contains({b, a})) next[a] = b;
  return next;
}

// Interior points where triangles are thin (the design's "interior points
// where triangles are large"), in the manner of Ruppert's refinement: the
// worst triangle below `min_angle_deg` gets its circumcentre, unless that
// lies outside the loop or in the diametral circle of a boundary edge, which
// is then split at its middle instead (its curve parameter halfway). A
// triangle whose smallest angle is a sharp corner of the loop (a crescent's
// tip, below 60 degrees: no interior point can widen it) or whose edges are
// already short is left. At most `max_points` points are added.
void refine(PlaneMesh& pm, double min_angle_deg, int max_points) {
  const auto at = [&](int i) -> const Point2& { return pm.q[static_cast<std::size_t>(i)]; };
  double mean_edge = 0;
  {
    const auto next = boundary_next(pm);
    for (const auto& [a, b] : next) mean_edge += std::hypot(at(b).x - at(a).x, at(b).y - at(a).y);
    mean_edge /= static_cast<double>(std::max<std::size_t>(1, next.size()));
  }
  std::set<std::array<int, 3>> left_alone;
  for (int added = 0; added < max_points;) {
    const auto next = boundary_next(pm);
    std::map<int, int> prev;
    for (const auto& [a, b] : next) prev[b] = a;
    // The worst triangle that can be mended.
    int worst = -1;
    double worst_angle = min_angle_deg;
    for (std::size_t t = 0; t < pm.tris.size(); ++t) {
      const auto& tri = pm.tris[t];
      if (left_alone.contains(tri)) continue;
      double smallest = 180;
      int corner = 0;
      for (int k = 0; k < 3; ++k) {
        const double a = angle_at(at(tri[static_cast<std::size_t>(k)]),
                                  at(tri[static_cast<std::size_t>((k + 1) % 3)]),
                                  at(tri[static_cast<std::size_t>((k + 2) % 3)]));
        if (a < smallest) smallest = a, corner = tri[static_cast<std::size_t>(k)];
      }
      if (smallest >= worst_angle) continue;
      if (next.contains(corner) &&
          angle_at(at(corner), at(next.at(corner)), at(prev.at(corner))) < 60 &&
          cross2(at(prev.at(corner)), at(corner), at(next.at(corner))) > 0)
        continue;  // a sharp convex corner of the loop
      double longest = 0;
      for (int k = 0; k < 3; ++k) {
        const Point2 &a = at(tri[static_cast<std::size_t>(k)]),
                     &b = at(tri[static_cast<std::size_t>((k + 1) % 3)]);
        longest = std::max(longest, std::hypot(b.x - a.x, b.y - a.y));
      }
      if (longest < 0.25 * mean_edge) continue;
      worst = static_cast<int>(t);
      worst_angle = smallest;
    }
    if (worst < 0) return;
    const auto tri = pm.tris[static_cast<std::size_t>(worst)];
    const Point2 &a = at(tri[0]), &b = at(tri[1]), &c = at(tri[2]);
    const double d = 2 * (a.x * (b.y - c.y) + b.x * (c.y - a.y) + c.x * (a.y - b.y));
    if (std::abs(d) < 1e-18) {
      left_alone.insert(tri);
      continue;
    }
    const double a2 = a.x * a.x + a.y * a.y, b2 = b.x * b.x + b.y * b.y, c2 = c.x * c.x + c.y * c.y;
    const Point2 centre{(a2 * (b.y - c.y) + b2 * (c.y - a.y) + c2 * (a.y - b.y)) / d,
                        (a2 * (c.x - b.x) + b2 * (a.x - c.x) + c2 * (b.x - a.x)) / d};
    // A boundary edge whose diametral circle holds the centre.
    int split = -1;
    double split_d = 1e300;
    for (const auto& [i, j] : next) {
      const Point2 m{0.5 * (at(i).x + at(j).x), 0.5 * (at(i).y + at(j).y)};
      const double r = 0.5 * std::hypot(at(j).x - at(i).x, at(j).y - at(i).y);
      const double dist = std::hypot(centre.x - m.x, centre.y - m.y);
      if (dist < r && dist < split_d) split = i, split_d = dist;
    }
    int inside = -1;
    for (std::size_t t = 0; t < pm.tris.size() && split < 0 && inside < 0; ++t)
      if (inside_triangle(centre, at(pm.tris[t][0]), at(pm.tris[t][1]), at(pm.tris[t][2])))
        inside = static_cast<int>(t);
    const int v = static_cast<int>(pm.q.size());
    if (split >= 0) {
      const int j = next.at(split);
      double s0 = pm.s[static_cast<std::size_t>(split)], s1 = pm.s[static_cast<std::size_t>(j)];
      if (s1 < s0) s1 += 1;  // across the start
      const double s = 0.5 * (s0 + s1);
      pm.q.push_back({0.5 * (at(split).x + at(j).x), 0.5 * (at(split).y + at(j).y)});
      pm.s.push_back(s - std::floor(s));
      bool found = false;
      for (std::size_t t = 0; t < pm.tris.size() && !found; ++t)
        for (std::size_t k = 0; k < 3 && !found; ++k)
          if (pm.tris[t][k] == split && pm.tris[t][(k + 1) % 3] == j) {
            const int o = pm.tris[t][(k + 2) % 3];
            pm.tris[t] = {split, v, o};
            pm.tris.push_back({v, j, o});
            found = true;
          }
      TOONFACE_CHECK(found, "refine(): a boundary edge without its triangle");
    } else if (inside >= 0) {
      pm.q.push_back(centre);
      pm.s.push_back(-1);
      const auto t = pm.tris[static_cast<std::size_t>(inside)];
      pm.tris[static_cast<std::size_t>(inside)] = {t[0], t[1], v};
      pm.tris.push_back({t[1], t[2], v});
      pm.tris.push_back({t[2], t[0], v});
    } else {
      left_alone.insert(tri);  // outside, yet no boundary edge encroached
      continue;
    }
    ++added;
    delaunay_flips(pm.q, pm.tris);
  }
}

Mesh to_mesh(const OMesh& m) {
  Mesh out;
  for (const auto v : m.vertices()) {
    const auto& p = m.point(v);
    out.vertices.emplace_back(p[0], p[1], p[2]);
  }
  for (const auto f : m.faces()) {
    std::array<int, 3> t{};
    int k = 0;
    for (const auto v : m.fv_range(f)) t[static_cast<std::size_t>(k++)] = v.idx();
    out.triangles.push_back(t);
  }
  return out;
}

double triangle_smallest_angle_deg(const Mesh& mesh, const std::array<int, 3>& t) {
  double worst = 180;
  for (std::size_t k = 0; k < 3; ++k) {
    const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(t[k])];
    const Eigen::Vector3d& b = mesh.vertices[static_cast<std::size_t>(t[(k + 1) % 3])];
    const Eigen::Vector3d& c = mesh.vertices[static_cast<std::size_t>(t[(k + 2) % 3])];
    const double cosine = (b - a).normalized().dot((c - a).normalized());
    worst = std::min(worst, std::acos(std::clamp(cosine, -1.0, 1.0)) * 180 / std::numbers::pi);
  }
  return worst;
}

}  // namespace

double smallest_angle_deg(const Mesh& mesh) {
  double worst = 180;
  for (const auto& t : mesh.triangles)
    worst = std::min(worst, triangle_smallest_angle_deg(mesh, t));
  return worst;
}

double thin_share(const Mesh& mesh, double angle_deg) {
  if (mesh.triangles.empty()) return 0;
  int thin = 0;
  for (const auto& t : mesh.triangles) thin += triangle_smallest_angle_deg(mesh, t) < angle_deg;
  return static_cast<double>(thin) / static_cast<double>(mesh.triangles.size());
}

std::vector<std::vector<int>> boundary_loops(const Mesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k)
      ++directed[{t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)]}];
  std::map<int, int> next;  // a boundary edge a -> b has no b -> a
  for (const auto& [e, n] : directed)
    if (!directed.contains({e.second, e.first})) next[e.first] = e.second;
  std::vector<std::vector<int>> loops;
  std::set<int> seen;
  for (const auto& [start, to] : next) {
    if (seen.contains(start)) continue;
    std::vector<int> loop;
    for (int v = start; !seen.contains(v) && next.contains(v); v = next[v]) {
      seen.insert(v);
      loop.push_back(v);
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

Result<Mesh> patch_inside(const std::vector<Eigen::Vector3d>& loop, const PatchSettings& settings,
                          const DepthOnParent& on_parent) {
  TOONFACE_CHECK(loop.size() >= 3, "patch_inside(): a loop of >= 3 points");
  TOONFACE_CHECK(settings.boundary_points >= 4 && settings.levels >= 0 && settings.levels <= 4,
                 "patch_inside(): >= 4 boundary points, 0..4 levels");
  const LoopCurve curve(loop);
  // At least boundary_points, and no edge longer than max_edge: a long
  // loop with detail (the fringe's scallops) keeps its shape.
  const int n = std::max(settings.boundary_points,
                         static_cast<int>(std::ceil(curve.length() / settings.max_edge)));
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) p.push_back(curve(static_cast<double>(i) / n));

  // The loop's plane: the two largest principal directions.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& v : p) mean += v / n;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& v : p) cov += (v - mean) * (v - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d e1 = eig.eigenvectors().col(2), e2 = eig.eigenvectors().col(1);
  std::vector<Point2> q;
  const auto project = [&] {
    // Facing out of the head (its centre near the origin), toward the
    // viewer for a decal on the front.
    if (e1.cross(e2).dot(mean) < 0) e2 = -e2;
    q.clear();
    for (const auto& v : p) q.push_back({(v - mean).dot(e1), (v - mean).dot(e2)});
  };
  project();
  // A loop wrapped round the head (the fringe) can cross itself in its
  // best-fit plane, when its depth spans more than its height; the front
  // view's plane shows it as drawn.
  if (self_crossing(q)) {
    e1 = Eigen::Vector3d::UnitX();
    e2 = Eigen::Vector3d::UnitY();
    project();
  }
  double area = 0;
  for (int i = 0; i < n; ++i)
    area +=
        cross2({0, 0}, q[static_cast<std::size_t>(i)], q[static_cast<std::size_t>((i + 1) % n)]);
  if (std::abs(area) < 1e-10) return Error{"the loop has no area in its plane"};
  std::vector<int> order(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) order[static_cast<std::size_t>(i)] = i;
  if (area < 0) {  // clockwise in the plane: triangulate it reversed, keep the loop's order
    std::reverse(q.begin(), q.end());
    std::reverse(order.begin(), order.end());
  }
  if (self_crossing(q)) return Error{"the loop crosses itself in its plane"};
  // A loop its centre sees whole (an eye, a mouth, an ear) is a fan about
  // that interior point: no sliver triangles. Any other (a brow's crescent)
  // is ear-clipped and flipped to Delaunay.
  Point2 centre{0, 0};
  for (const Point2& v : q) centre.x += v.x / n, centre.y += v.y / n;
  bool star = true;
  for (int i = 0; i < n; ++i)
    star = star && cross2(q[static_cast<std::size_t>(i)], q[static_cast<std::size_t>((i + 1) % n)],
                          centre) > 1e-9;
  std::vector<std::array<int, 3>> tris;
  if (star) {
    for (int i = 0; i < n; ++i) tris.push_back({i, (i + 1) % n, n});  // n: the centre
  } else {
    tris = ear_clip(q);
    if (static_cast<int>(tris.size()) != n - 2) return Error{"the loop could not be triangulated"};
    delaunay_flips(q, tris);
  }

  PlaneMesh pm{q, {}, tris};
  for (int j = 0; j < n; ++j)
    pm.s.push_back(static_cast<double>(order[static_cast<std::size_t>(j)]) / n);
  if (star) {  // the centre, inside
    pm.q.push_back(centre);
    pm.s.push_back(-1);
  }
  refine(pm, settings.min_angle_deg, 4 * n);

  // The boundary first, in the loop's order (by curve parameter), then the
  // interior; counter-clockwise in the plane is outward.
  std::vector<int> boundary, interior;
  for (std::size_t i = 0; i < pm.q.size(); ++i)
    (pm.s[i] >= 0 ? boundary : interior).push_back(static_cast<int>(i));
  std::sort(boundary.begin(), boundary.end(), [&](int a, int b) {
    return pm.s[static_cast<std::size_t>(a)] < pm.s[static_cast<std::size_t>(b)];
  });
  OMesh m;
  std::vector<OMesh::VertexHandle> handles(pm.q.size());
  std::map<int, double> param;  // each boundary vertex's curve parameter, to put new ones back
  for (int i : boundary) {
    const double s = pm.s[static_cast<std::size_t>(i)];
    const Eigen::Vector3d v = curve(s);
    handles[static_cast<std::size_t>(i)] = m.add_vertex({v.x(), v.y(), v.z()});
    param[handles[static_cast<std::size_t>(i)].idx()] = s;
  }
  for (int i : interior) {  // in the plane; moved onto the parent below if a decal
    const Point2& c = pm.q[static_cast<std::size_t>(i)];
    const Eigen::Vector3d v = mean + c.x * e1 + c.y * e2;
    handles[static_cast<std::size_t>(i)] = m.add_vertex({v.x(), v.y(), v.z()});
  }
  for (const auto& t : pm.tris)
    m.add_face(handles[static_cast<std::size_t>(t[0])], handles[static_cast<std::size_t>(t[1])],
               handles[static_cast<std::size_t>(t[2])]);

  OpenMesh::Subdivider::Uniform::ModifiedButterflyT<OMesh> butterfly;
  for (int level = 0; level < settings.levels; ++level) {
    const int before = static_cast<int>(m.n_vertices());
    butterfly.attach(m);
    butterfly(1);
    butterfly.detach();
    // Old vertices keep their indices; a new boundary vertex lies between
    // two old ones along the boundary.
    for (const auto& b : boundary_loops(to_mesh(m))) {
      const int k = static_cast<int>(b.size());
      for (int i = 0; i < k; ++i) {
        const int v = b[static_cast<std::size_t>(i)];
        if (v < before) continue;
        const int prev = b[static_cast<std::size_t>((i + k - 1) % k)];
        const int next = b[static_cast<std::size_t>((i + 1) % k)];
        if (!param.contains(prev) || !param.contains(next)) continue;
        double s0 = param[prev], s1 = param[next];
        if (std::abs(s1 - s0) > 0.5) (s1 < s0 ? s1 : s0) += 1;  // across the start
        const double s = 0.5 * (s0 + s1);
        param[v] = s - std::floor(s);
        const Eigen::Vector3d on = curve(param[v]);
        m.set_point(OMesh::VertexHandle(v), {on.x(), on.y(), on.z()});
      }
    }
  }
  // The butterfly's interpolating stencils, cut short at the boundary, pull
  // the new vertices near a sharp corner out of shape: at a lid's tip (3.7
  // deg on the curve, 10 on the coarse loop) the boundary snapped onto the
  // curve narrows the wedge past the new interior vertices, which fold
  // (0.4 deg after one level). Vertices of a triangle turned against the
  // loop's plane go to their neighbours' mean until none is; then rounds of
  // tangential Laplacian smoothing (each vertex toward its neighbours' mean
  // within its tangent plane, so the surface's shape is kept, and only
  // where no triangle of it turns) even the rest out.
  const Eigen::Vector3d facing = e1.cross(e2);
  const auto point_of = [&](OMesh::VertexHandle v) {
    const auto& q = m.point(v);
    return Eigen::Vector3d(q[0], q[1], q[2]);
  };
  const auto face_normal = [&](OMesh::FaceHandle f) {
    std::array<Eigen::Vector3d, 3> c;
    int i = 0;
    for (const auto w : m.fv_range(f)) c[static_cast<std::size_t>(i++)] = point_of(w);
    return Eigen::Vector3d((c[1] - c[0]).cross(c[2] - c[0]));
  };
  const auto turned = [&](OMesh::VertexHandle v) {
    for (const auto f : m.vf_range(v))
      if (face_normal(f).dot(facing) <= 0) return true;
    return false;
  };
  const auto neighbours_mean = [&](OMesh::VertexHandle v) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int k = 0;
    for (const auto w : m.vv_range(v)) sum += point_of(w), ++k;
    return Eigen::Vector3d(sum / k);
  };
  const auto set = [&](OMesh::VertexHandle v, const Eigen::Vector3d& p) {
    m.set_point(v, {p.x(), p.y(), p.z()});
  };
  for (int round = 0; round < 50; ++round) {
    bool any = false;
    for (const auto v : m.vertices())
      if (!m.is_boundary(v) && turned(v)) set(v, neighbours_mean(v)), any = true;
    if (!any) break;
  }
  // `lift`: the moved vertex put back on the parent (its depth there).
  const auto smooth = [&](bool lift) {
    for (int round = 0; round < settings.smoothing_rounds; ++round)
      for (const auto v : m.vertices()) {
        if (m.is_boundary(v)) continue;
        Eigen::Vector3d normal = Eigen::Vector3d::Zero();
        for (const auto f : m.vf_range(v)) normal += face_normal(f);
        if (normal.norm() < 1e-15) continue;
        normal.normalize();
        const Eigen::Vector3d p0 = point_of(v);
        Eigen::Vector3d d = neighbours_mean(v) - p0;
        d -= d.dot(normal) * normal;
        Eigen::Vector3d p = p0 + 0.5 * d;
        if (lift) {
          const auto z = on_parent(p.x(), p.y());
          if (!z) continue;
          p.z() = *z;
        }
        set(v, p);
        if (turned(v)) set(v, p0);
      }
  };
  smooth(false);
  // A decal's interior on its parent, an extrusion's raised from it, then
  // smoothed again on that surface (the nose's steep sides stretched its
  // triangles: 35% below 10 deg).
  if (on_parent) {
    for (const auto v : m.vertices()) {
      if (m.is_boundary(v)) continue;
      auto pt = m.point(v);
      if (const auto z = on_parent(pt[0], pt[1])) {
        pt[2] = *z;
        m.set_point(v, pt);
      }
    }
    smooth(true);
  }
  // What a crescent's tip still leaves (triangles of 1 deg whose shortest
  // edge is a fraction of the others, which a key deformation can turn
  // over): each one's shortest edge collapsed, an interior end into the
  // other where there is one.
  m.request_vertex_status();
  m.request_edge_status();
  m.request_face_status();
  for (int round = 0; round < 64; ++round) {
    OMesh::HalfedgeHandle worst;
    double worst_angle = settings.collapse_below_deg;
    for (const auto f : m.faces()) {
      if (m.status(f).deleted()) continue;
      std::array<OMesh::HalfedgeHandle, 3> h;
      int i = 0;
      for (const auto he : m.fh_range(f)) h[static_cast<std::size_t>(i++)] = he;
      double smallest = 180;
      std::size_t shortest = 0;
      for (std::size_t k = 0; k < 3; ++k) {
        const Eigen::Vector3d a = point_of(m.from_vertex_handle(h[k]));
        const Eigen::Vector3d b = point_of(m.to_vertex_handle(h[k]));
        const Eigen::Vector3d c = point_of(m.to_vertex_handle(h[(k + 1) % 3]));
        // The angle opposite edge k (at c) is the smallest when edge k is the shortest.
        const double cosine = (a - c).normalized().dot((b - c).normalized());
        const double angle = std::acos(std::clamp(cosine, -1.0, 1.0)) * 180 / std::numbers::pi;
        if (angle < smallest) smallest = angle, shortest = k;
      }
      if (smallest >= worst_angle) continue;
      OMesh::HalfedgeHandle he = h[shortest];
      if (m.is_boundary(m.from_vertex_handle(he)) && !m.is_boundary(m.to_vertex_handle(he)))
        he = m.opposite_halfedge_handle(he);  // remove the interior end
      if (m.is_boundary(m.from_vertex_handle(he)) && m.is_boundary(m.to_vertex_handle(he)) &&
          !m.is_boundary(m.edge_handle(he)))
        continue;  // an interior edge between two boundary vertices would pinch the disc
      if (!m.is_collapse_ok(he)) continue;
      worst = he;
      worst_angle = smallest;
    }
    if (!worst.is_valid()) break;
    m.collapse(worst);
  }
  m.garbage_collection();
  return to_mesh(m);
}

}  // namespace toonface::vdfes
