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
  for (int round = 0; round < 100; ++round) {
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

}  // namespace

double smallest_angle_deg(const Mesh& mesh) {
  double worst = 180;
  for (const auto& t : mesh.triangles)
    for (std::size_t k = 0; k < 3; ++k) {
      const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(t[k])];
      const Eigen::Vector3d& b = mesh.vertices[static_cast<std::size_t>(t[(k + 1) % 3])];
      const Eigen::Vector3d& c = mesh.vertices[static_cast<std::size_t>(t[(k + 2) % 3])];
      const double cosine = (b - a).normalized().dot((c - a).normalized());
      worst = std::min(worst, std::acos(std::clamp(cosine, -1.0, 1.0)) * 180 / std::numbers::pi);
    }
  return worst;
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

  OMesh m;
  std::vector<OMesh::VertexHandle> handles;
  for (int i = 0; i < n; ++i) {
    const auto& v = p[static_cast<std::size_t>(i)];
    handles.push_back(m.add_vertex({v.x(), v.y(), v.z()}));
  }
  if (star) {  // the centre, in the plane; moved onto the parent below if a decal
    const Eigen::Vector3d c = mean + centre.x * e1 + centre.y * e2;
    handles.push_back(m.add_vertex({c.x(), c.y(), c.z()}));
    order.push_back(n);
  }
  for (const auto& t : tris) {
    // Indices into the (possibly reversed) plane order, back to the loop's;
    // counter-clockwise in the plane is outward.
    const int a = order[static_cast<std::size_t>(t[0])], b = order[static_cast<std::size_t>(t[1])],
              c = order[static_cast<std::size_t>(t[2])];
    m.add_face(handles[static_cast<std::size_t>(a)], handles[static_cast<std::size_t>(b)],
               handles[static_cast<std::size_t>(c)]);
  }

  // Each boundary vertex's curve parameter, to put the new ones back on it.
  std::map<int, double> param;
  for (int i = 0; i < n; ++i) param[i] = static_cast<double>(i) / n;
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
  if (on_parent) {
    for (const auto v : m.vertices()) {
      if (m.is_boundary(v)) continue;
      auto pt = m.point(v);
      if (const auto z = on_parent(pt[0], pt[1])) {
        pt[2] = *z;
        m.set_point(v, pt);
      }
    }
  }
  return to_mesh(m);
}

}  // namespace toonface::vdfes
