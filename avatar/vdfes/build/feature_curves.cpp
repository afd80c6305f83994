#include "avatar/vdfes/build/feature_curves.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "common/check.hpp"

namespace toonface::vdfes {

std::optional<double> front_depth(const Mesh& surface, Point2 xy) {
  // Orthographic rays along -z: a crossing is where (x, y) is inside the
  // triangle's projection; its depth by the barycentric weights.
  std::optional<double> best;
  for (const auto& t : surface.triangles) {
    const Eigen::Vector3d& a = surface.vertices[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d& b = surface.vertices[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3d& c = surface.vertices[static_cast<std::size_t>(t[2])];
    // Most triangles are nowhere near the ray: their box first.
    if (xy.x < std::min({a.x(), b.x(), c.x()}) || xy.x > std::max({a.x(), b.x(), c.x()}) ||
        xy.y < std::min({a.y(), b.y(), c.y()}) || xy.y > std::max({a.y(), b.y(), c.y()}))
      continue;
    const double det = (b.y() - c.y()) * (a.x() - c.x()) + (c.x() - b.x()) * (a.y() - c.y());
    // Only triangles facing the viewer, and not edge-on: at the hair's flat
    // cut a ray can cross nothing but a nearly horizontal triangle of the
    // back, and the fringe hanging there took the back of the head's depth.
    const double nz = det;  // twice the projected area: the normal's z times |e1 x e2|
    const double area = (b - a).cross(c - a).norm();
    if (nz <= 0.1 * area) continue;
    const double wa = ((b.y() - c.y()) * (xy.x - c.x()) + (c.x() - b.x()) * (xy.y - c.y())) / det;
    const double wb = ((c.y() - a.y()) * (xy.x - c.x()) + (a.x() - c.x()) * (xy.y - c.y())) / det;
    const double wc = 1 - wa - wb;
    constexpr double kEdge = -1e-9;  // a ray through an edge counts for both triangles
    if (wa < kEdge || wb < kEdge || wc < kEdge) continue;
    const double z = wa * a.z() + wb * b.z() + wc * c.z();
    if (!best || z > *best) best = z;
  }
  return best;
}

namespace {

// The surface's depth at its edge nearest `p` straight above or below it
// (steps of 0.005 head units, half a unit at most).
std::optional<double> depth_straight_above_or_below(const Mesh& surface, Point2 p) {
  for (int k = 1; k <= 100; ++k)
    for (const double dy : {0.005 * k, -0.005 * k})
      if (const auto z = front_depth(surface, {p.x, p.y + dy})) return z;
  return std::nullopt;
}

}  // namespace

std::optional<double> decal_depth(const Mesh& surface, Point2 xy) {
  if (const auto z = front_depth(surface, xy)) return z;
  return depth_straight_above_or_below(surface, xy);
}

Result<std::vector<Eigen::Vector3d>> lift_onto_surface(const std::vector<Point2>& front,
                                                       const Mesh& surface, double offset) {
  std::vector<std::optional<double>> z;
  bool any = false;
  for (const Point2& p : front) {
    z.push_back(front_depth(surface, p));
    any = any || z.back().has_value();
  }
  if (!any) return Error{"the curve is wholly outside its parent's front silhouette"};
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < front.size(); ++i) {
    double depth = 0;
    if (z[i]) {
      depth = *z[i];
    } else if (const auto edge = depth_straight_above_or_below(surface, front[i])) {
      depth = *edge;  // hanging off the parent (a fringe below the hair): its edge's depth
    } else {
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < front.size(); ++k) {
        const double d = std::hypot(front[k].x - front[i].x, front[k].y - front[i].y);
        if (z[k] && d < best) best = d, depth = *z[k];
      }
    }
    out.emplace_back(front[i].x, front[i].y, depth + offset);
  }
  return out;
}

std::vector<Eigen::Vector3d> mirrored(const std::vector<Eigen::Vector3d>& curve) {
  std::vector<Eigen::Vector3d> out;
  for (auto it = curve.rbegin(); it != curve.rend(); ++it)
    out.emplace_back(-it->x(), it->y(), it->z());
  return out;
}

namespace {

// A loop split at its highest and lowest points into two branches, each
// running from the top down; nullopt for a loop without height.
std::optional<std::array<std::vector<Point2>, 2>> branches(const std::vector<Point2>& loop) {
  std::size_t top = 0, bottom = 0;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    if (loop[i].y > loop[top].y) top = i;
    if (loop[i].y < loop[bottom].y) bottom = i;
  }
  if (top == bottom) return std::nullopt;
  std::array<std::vector<Point2>, 2> out;
  const std::size_t n = loop.size();
  for (std::size_t i = top;; i = (i + 1) % n) {
    out[0].push_back(loop[i]);
    if (i == bottom) break;
  }
  for (std::size_t i = top;; i = (i + n - 1) % n) {
    out[1].push_back(loop[i]);
    if (i == bottom) break;
  }
  return out;
}

// The branch's x at height y (linear between its points; held at the ends).
double x_at(const std::vector<Point2>& branch, double y) {
  for (std::size_t i = 0; i + 1 < branch.size(); ++i) {
    const Point2 a = branch[i], b = branch[i + 1];
    if ((a.y - y) * (b.y - y) <= 0 && a.y != b.y)
      return a.x + (b.x - a.x) * (y - a.y) / (b.y - a.y);
  }
  return std::abs(branch.front().y - y) < std::abs(branch.back().y - y) ? branch.front().x
                                                                        : branch.back().x;
}

// How far a point set is from its best plane: the smallest eigenvalue of
// its covariance.
double unflatness(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p / static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) cov += (p - mean) * (p - mean).transpose();
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvalues()(0);
}

// A patch drawn at the front (x, y) and the side (depth as -x at longitude
// 90): the 3D loop through the front loop's points.
std::optional<std::vector<Eigen::Vector3d>> profiled_loop(const std::vector<Point2>& front,
                                                          const std::vector<Point2>& side) {
  const auto f = branches(front), s = branches(side);
  if (!f || !s) return std::nullopt;
  std::optional<std::vector<Eigen::Vector3d>> best;
  double best_unflat = 0;
  for (int pairing = 0; pairing < 2; ++pairing) {
    std::vector<Eigen::Vector3d> loop;
    for (int b = 0; b < 2; ++b) {
      const auto& side_branch = (*s)[static_cast<std::size_t>(b ^ pairing)];
      const auto& points = (*f)[static_cast<std::size_t>(b)];
      // Front branch 0 runs top to bottom and branch 1 back up, so the loop
      // keeps the drawing's order; the shared top and bottom come once.
      if (b == 0) {
        for (std::size_t i = 0; i < points.size(); ++i)
          loop.emplace_back(points[i].x, points[i].y, -x_at(side_branch, points[i].y));
      } else {
        for (std::size_t i = points.size() - 2; i >= 1; --i)
          loop.emplace_back(points[i].x, points[i].y, -x_at(side_branch, points[i].y));
      }
    }
    const double u = unflatness(loop);
    if (!best || u < best_unflat) best = std::move(loop), best_unflat = u;
  }
  return best;
}

}  // namespace

double decal_offset(const CharacterTemplate& character, const Component& component) {
  int levels = 0;
  const Component* a = &component;
  while (a->type != ComponentType::kClosed && !a->parent.empty()) {
    a = character.find(a->parent);
    TOONFACE_CHECK(a != nullptr, "decal_offset(): a component of the character");
    ++levels;
  }
  // Decals on one patch overlap it and each other (a pupil and a lid on an
  // eye); those on a closed surface lie side by side.
  int earlier = 0;
  const Component* parent = character.find(component.parent);
  if (parent && parent->type != ComponentType::kClosed)
    for (const Component& sibling : character.components) {
      if (sibling.name == component.name) break;
      earlier += sibling.parent == component.parent;
    }
  return 0.01 * levels + 0.01 * earlier;
}

Result<std::map<std::string, FeatureCurve>> feature_curves(
    const Sketches& sketches, const std::map<std::string, Mesh>& closed) {
  const CharacterTemplate& c = sketches.character;
  const SketchView& front = *sketches.sets.front().at({0, 0});
  const SketchView& side = *sketches.sets.front().at({0, 90});
  std::map<std::string, FeatureCurve> out;
  // The surface of the nearest closed ancestor.
  const auto ground = [&](const Component& comp) -> const Mesh* {
    const Component* a = &comp;
    while (a->type != ComponentType::kClosed && !a->parent.empty()) a = c.find(a->parent);
    const auto mesh = closed.find(a->name);
    return a->type == ComponentType::kClosed && mesh != closed.end() ? &mesh->second : nullptr;
  };
  // An extrusion's base is on its parent (no offset): the nose grows out of it.
  const auto lifted = [&](const Component& comp, const Stroke& stroke) -> Result<FeatureCurve> {
    const Mesh* mesh = ground(comp);
    if (!mesh) return Error{"component '" + comp.name + "': no closed ancestor to lie on"};
    const double offset = comp.type == ComponentType::kExtrude ? 0.0 : decal_offset(c, comp);
    auto points = lift_onto_surface(stroke.points, *mesh, offset);
    if (!points.ok()) return Error{"component '" + comp.name + "': " + points.error().message};
    return FeatureCurve{std::move(points).value(), stroke.closed};
  };
  for (const Component& comp : c.components) {
    if (comp.type == ComponentType::kClosed || comp.depth == DepthRule::kMirror) continue;
    for (const std::string& role : comp.roles) {
      const std::string key = comp.name + "." + role;
      const Stroke* at_front = front.find(comp.name, role);
      if (comp.depth == DepthRule::kSurface ||
          (comp.type == ComponentType::kExtrude && role == "base")) {
        if (!at_front)
          return Error{"component '" + comp.name + "': " + role + " not drawn at the front"};
        auto curve = lifted(comp, *at_front);
        if (!curve.ok()) return curve.error();
        out[key] = std::move(curve).value();
      } else if (comp.type == ComponentType::kExtrude) {  // the profile, in the mid-plane
        const Stroke* at_side = side.find(comp.name, role);
        if (!at_side)
          return Error{"component '" + comp.name + "': " + role + " not drawn at the side"};
        FeatureCurve curve{{}, at_side->closed};
        for (const Point2& p : at_side->points) curve.points.emplace_back(0, p.y, -p.x);
        out[key] = std::move(curve);
      } else {  // a profiled patch
        const Stroke* at_side = side.find(comp.name, role);
        if (!at_front || !at_side)
          return Error{"component '" + comp.name + "': " + role +
                       " is profiled from the front and side views: drawn in both"};
        auto loop = profiled_loop(at_front->points, at_side->points);
        if (!loop) return Error{"component '" + comp.name + "': " + role + " has no height"};
        out[key] = {std::move(*loop), true};
      }
    }
  }
  for (const Component& comp : c.components) {
    if (comp.depth != DepthRule::kMirror) continue;
    for (const std::string& role : comp.roles) {
      const auto partner = out.find(comp.mirror + "." + role);
      if (partner == out.end())
        return Error{"component '" + comp.name + "': its mirror '" + comp.mirror + "' has no " +
                     role};
      out[comp.name + "." + role] = {mirrored(partner->second.points), partner->second.closed};
    }
  }
  return out;
}

CurveError curve_error(const std::vector<Eigen::Vector3d>& truth,
                       const std::vector<Eigen::Vector3d>& curve, bool closed, double px_per_unit) {
  CurveError e;
  if (truth.empty() || curve.size() < 2)
    return {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  const std::size_t segments = closed ? curve.size() : curve.size() - 1;
  for (const Eigen::Vector3d& p : truth) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < segments; ++i) {
      const Eigen::Vector3d& a = curve[i];
      const Eigen::Vector3d& b = curve[(i + 1) % curve.size()];
      const Eigen::Vector3d ab = b - a;
      const double len2 = ab.squaredNorm();
      const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      best = std::min(best, (a + t * ab - p).norm());
    }
    e.mean_px += best * px_per_unit / static_cast<double>(truth.size());
    e.max_px = std::max(e.max_px, best * px_per_unit);
  }
  return e;
}

}  // namespace toonface::vdfes
