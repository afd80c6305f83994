#include "avatar/vdfes/build/key_deformation.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>

#include "avatar/vdfes/build/feature_curves.hpp"
#include "common/check.hpp"
#include "common/stats.hpp"

namespace toonface::vdfes {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kReachPx = 8.0;    // a vertex is pulled onto a stroke this near (design 2)
constexpr double kHiddenBy = 0.02;  // head units of occluder in front before a vertex is hidden

bool loop_role(const std::string& role) {
  return role == "outline" || role == "base";
}

// A closed polyline resampled to `n` points evenly along its length.
std::vector<Vector2d> resampled(const std::vector<Vector2d>& loop, int n) {
  std::vector<double> at{0};
  for (std::size_t i = 0; i < loop.size(); ++i)
    at.push_back(at.back() + (loop[(i + 1) % loop.size()] - loop[i]).norm());
  std::vector<Vector2d> out;
  std::size_t seg = 0;
  for (int k = 0; k < n; ++k) {
    const double target = at.back() * k / n;
    while (seg + 1 < loop.size() && at[seg + 1] < target) ++seg;
    const double len = at[seg + 1] - at[seg];
    const double t = len > 0 ? (target - at[seg]) / len : 0;
    out.push_back(loop[seg] + t * (loop[(seg + 1) % loop.size()] - loop[seg]));
  }
  return out;
}

struct Shape2 {
  Vector2d mean;
  double spread = 0;  // RMS distance from the mean
  double angle = 0;   // of the principal axis, radians
  bool elongated = false;
};

Shape2 shape_of(const std::vector<Vector2d>& loop) {
  const auto p = resampled(loop, 64);
  Shape2 s;
  s.mean = Vector2d::Zero();
  for (const auto& v : p) s.mean += v / static_cast<double>(p.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& v : p)
    cov += (v - s.mean) * (v - s.mean).transpose() / static_cast<double>(p.size());
  s.spread = std::sqrt(cov.trace());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Vector2d axis = eig.eigenvectors().col(1);
  s.angle = std::atan2(axis.y(), axis.x());
  s.elongated = eig.eigenvalues()(1) > 2 * eig.eigenvalues()(0);
  return s;
}

// Each point of `model` (a loop in the view) matched to the drawn loop by
// arc length: both parameterised from 0 to 1, the drawn one turned to the
// cyclic offset and direction that bring the two closest (least squares
// over 256 offsets). The design's closest point cannot reach a drawn spike
// (the nose's sharpened base at longitude 45: a 10 px tip stayed 5.5 px
// off); after the similarity the two loops run alike.
std::vector<Vector2d> matched_by_length(const std::vector<Vector2d>& model,
                                        const std::vector<Vector2d>& drawn) {
  const int n = static_cast<int>(model.size());
  std::vector<double> at{0};
  for (int i = 0; i < n; ++i)
    at.push_back(
        at.back() +
        (model[static_cast<std::size_t>((i + 1) % n)] - model[static_cast<std::size_t>(i)]).norm());
  constexpr int kDense = 512;
  const auto dense = resampled(drawn, kDense);
  const auto on_drawn = [&](double s, bool reversed) {
    s -= std::floor(s);
    if (reversed) s = 1 - s;
    const double x = s * kDense;
    const int k = static_cast<int>(std::floor(x)) % kDense;
    const double t = x - std::floor(x);
    return Vector2d((1 - t) * dense[static_cast<std::size_t>(k)] +
                    t * dense[static_cast<std::size_t>((k + 1) % kDense)]);
  };
  double best = std::numeric_limits<double>::infinity();
  double best_offset = 0;
  bool best_reversed = false;
  for (const bool reversed : {false, true})
    for (int o = 0; o < 256; ++o) {
      double cost = 0;
      for (int i = 0; i < n; ++i)
        cost += (on_drawn(at[static_cast<std::size_t>(i)] / at.back() + o / 256.0, reversed) -
                 model[static_cast<std::size_t>(i)])
                    .squaredNorm();
      if (cost < best) best = cost, best_offset = o / 256.0, best_reversed = reversed;
    }
  // Refined about the best offset, a 64th of a step at a time.
  const double coarse = best_offset;
  for (int o = -64; o <= 64; ++o) {
    const double off = coarse + o / (256.0 * 64);
    double cost = 0;
    for (int i = 0; i < n; ++i)
      cost += (on_drawn(at[static_cast<std::size_t>(i)] / at.back() + off, best_reversed) -
               model[static_cast<std::size_t>(i)])
                  .squaredNorm();
    if (cost < best) best = cost, best_offset = off;
  }
  std::vector<Vector2d> out;
  for (int i = 0; i < n; ++i)
    out.push_back(
        on_drawn(at[static_cast<std::size_t>(i)] / at.back() + best_offset, best_reversed));
  return out;
}

// The occluders' triangles in the view's frame, facing the viewer.
struct Occluders {
  std::vector<std::array<Vector3d, 3>> triangles;

  bool hides(const Vector3d& q) const {
    for (const auto& t : triangles) {
      const Vector3d &a = t[0], &b = t[1], &c = t[2];
      const double det = (b.y() - c.y()) * (a.x() - c.x()) + (c.x() - b.x()) * (a.y() - c.y());
      if (det <= 1e-15) continue;
      const double wa =
          ((b.y() - c.y()) * (q.x() - c.x()) + (c.x() - b.x()) * (q.y() - c.y())) / det;
      const double wb =
          ((c.y() - a.y()) * (q.x() - c.x()) + (a.x() - c.x()) * (q.y() - c.y())) / det;
      const double wc = 1 - wa - wb;
      if (wa < 0 || wb < 0 || wc < 0) continue;
      if (wa * a.z() + wb * b.z() + wc * c.z() > q.z() + kHiddenBy) return true;
    }
    return false;
  }
};

std::vector<Point2> projected_loop(const std::vector<Vector3d>& v, const std::vector<int>& loop,
                                   View view) {
  std::vector<Point2> out;
  for (int i : loop) {
    const Vector3d q = view_of(v[static_cast<std::size_t>(i)], view);
    out.push_back({q.x(), q.y()});
  }
  return out;
}

std::vector<Vector2d> as_vectors(const std::vector<Point2>& p) {
  std::vector<Vector2d> out;
  for (const Point2& q : p) out.emplace_back(q.x, q.y);
  return out;
}

// The component mapped by the 2D similarity taking its projected boundary
// onto the drawn loop, in the view's frame (design 2, "The similarity"):
// translation between the means, scale by the RMS spread, the turn between
// the principal axes when both loops are elongated; depth scaled alike
// about the boundary's mean depth.
std::vector<Vector3d> similar_onto(std::vector<Vector3d> v, const std::vector<int>& boundary,
                                   const Stroke& loop, View view) {
  const Shape2 from = shape_of(as_vectors(projected_loop(v, boundary, view)));
  const Shape2 to = shape_of(as_vectors(loop.points));
  const double scale = from.spread > 1e-12 ? to.spread / from.spread : 1.0;
  double turn = 0;
  if (from.elongated && to.elongated) {
    turn = std::remainder(to.angle - from.angle, std::numbers::pi);
    if (std::abs(turn) > std::numbers::pi / 6) turn = 0;  // an axis swap, not a turn
  }
  const Eigen::Rotation2Dd r(turn);
  double depth = 0;
  for (int i : boundary)
    depth +=
        view_of(v[static_cast<std::size_t>(i)], view).z() / static_cast<double>(boundary.size());
  for (Vector3d& p : v) {
    const Vector3d q = view_of(p, view);
    const Vector2d xy = to.mean + scale * (r * (Vector2d(q.x(), q.y()) - from.mean));
    p = world_of({xy.x(), xy.y(), depth + scale * (q.z() - depth)}, view);
  }
  return v;
}

// Eq. (2) over the component's mesh, its similarity-aligned shape's detail
// kept: per iteration each `seen` boundary vertex pulled onto its loop
// stroke (matched by arc length, no reach: a lid closing moves its lower
// edge 30 px), each contour vertex not on the boundary onto the closest
// point of its silhouette or profile within `reach` (an open stroke's ends
// aside), keeping depth.
std::vector<Vector3d> fitted_to_strokes(const ComponentMesh& cm, const Component& comp,
                                        std::vector<Vector3d> v,
                                        const std::vector<const Stroke*>& strokes,
                                        const std::vector<int>& seen, View view, double reach) {
  LaplacianFit solver(cm.mesh);
  const std::vector<Vector3d> aligned = v;
  const std::set<int> on_boundary(cm.boundary.begin(), cm.boundary.end());
  const std::set<int> visible(seen.begin(), seen.end());
  const double weight = comp.solver.constraint;
  for (int it = 0; it < std::max(1, comp.solver.iterations); ++it) {
    std::vector<LaplacianFit::Pull> pulls;
    for (const Stroke* s : strokes) {
      if (loop_role(s->role)) {
        const auto targets = matched_by_length(as_vectors(projected_loop(v, cm.boundary, view)),
                                               as_vectors(s->points));
        for (std::size_t k = 0; k < cm.boundary.size(); ++k) {
          const int i = cm.boundary[k];
          if (!visible.contains(i)) continue;
          const Vector3d q = view_of(v[static_cast<std::size_t>(i)], view);
          pulls.push_back({i, world_of({targets[k].x(), targets[k].y(), q.z()}, view), weight});
        }
        continue;
      }
      for (int i : contour_vertices(Mesh{v, cm.mesh.triangles}, view)) {
        if (on_boundary.contains(i)) continue;
        const Vector3d q = view_of(v[static_cast<std::size_t>(i)], view);
        const auto c = closest_on_polyline(s->points, s->closed, {q.x(), q.y()});
        if (!c || c->distance >= reach || (!s->closed && c->at_end)) continue;
        pulls.push_back({i, world_of({c->point.x, c->point.y, q.z()}, view), weight});
      }
    }
    if (pulls.empty()) break;
    v = solver.solve(aligned, comp.solver.laplacian, pulls, v, 1e-4);
  }
  return v;
}

// A decal stays on its parent: moved in the image plane it kept its depth,
// and stretched over a bulge (a lid closing over its eye) it went under it.
// Each vertex under the parent's posed surface (`parent`, the parent's
// vertices with `triangles`) goes back out to it along the view ray, at
// `offset`; never in.
std::vector<Vector3d> kept_on_parent(std::vector<Vector3d> v,
                                     const std::vector<std::array<int, 3>>& triangles,
                                     const std::vector<Vector3d>& parent, double offset,
                                     View view) {
  Mesh surface{{}, triangles};
  for (const Vector3d& p : parent) surface.vertices.push_back(view_of(p, view));
  for (Vector3d& p : v) {
    Vector3d q = view_of(p, view);
    const auto z = front_depth(surface, {q.x(), q.y()});
    if (z && q.z() < *z + offset) {
      q.z() = *z + offset;
      p = world_of(q, view);
    }
  }
  return v;
}

}  // namespace

std::vector<Stroke> strokes_at(const Sketches& sketches, const SketchSet& set, View view) {
  if (const SketchView* drawn = set.at(view)) return drawn->strokes;
  if (!sketches.character.symmetric || view.longitude_deg >= 0) return {};
  const SketchView* other = set.at({view.latitude_deg, -view.longitude_deg});
  if (!other) return {};
  std::vector<Stroke> out;
  for (Stroke s : other->strokes) {
    const Component* c = sketches.character.find(s.component);
    if (c && !c->mirror.empty()) s.component = c->mirror;
    std::reverse(s.points.begin(), s.points.end());
    for (Point2& p : s.points) p.x = -p.x;
    out.push_back(std::move(s));
  }
  return out;
}

KeyPose undeformed(const BaseModel& base, View view) {
  KeyPose pose{view, {}, {}};
  for (const ComponentMesh& c : base.components) {
    pose.vertices.push_back(c.mesh.vertices);
    pose.fitted.push_back(false);
  }
  return pose;
}

KeyPose key_deformation(const BaseModel& base, const Sketches& sketches,
                        const std::vector<Stroke>& strokes, View view) {
  const double px = measure_px_per_unit(sketches.character);
  const double reach = kReachPx / px;
  KeyPose pose{view, {}, {}};
  Occluders occluders;
  for (const ComponentMesh& cm : base.components) {
    const Component* comp = sketches.character.find(cm.name);
    TOONFACE_CHECK(comp != nullptr, "key_deformation(): a base model of this character");
    // Where the parent's key deformation carries it.
    std::vector<Vector3d> v = cm.mesh.vertices;
    if (cm.parent >= 0) {
      const Mesh& parent = base.components[static_cast<std::size_t>(cm.parent)].mesh;
      const auto& moved = pose.vertices[static_cast<std::size_t>(cm.parent)];
      for (std::size_t i = 0; i < v.size(); ++i) v[i] += carried(cm.attachment[i], parent, moved);
    }
    std::vector<const Stroke*> mine;
    for (const Stroke& s : strokes)
      if (s.component == cm.name) mine.push_back(&s);
    const Stroke* loop = nullptr;
    for (const Stroke* s : mine)
      if (loop_role(s->role)) loop = s;

    // Which boundary vertices the view sees (a closed component has none).
    std::vector<int> seen;
    for (int i : cm.boundary)
      if (!occluders.hides(view_of(v[static_cast<std::size_t>(i)], view))) seen.push_back(i);
    const bool closed = comp->type == ComponentType::kClosed;
    const bool fit = !mine.empty() && (closed || seen.size() >= 3 || !loop);
    if (fit) {
      if (loop) v = similar_onto(std::move(v), cm.boundary, *loop, view);
      v = fitted_to_strokes(cm, *comp, std::move(v), mine, seen, view, reach);
      if (comp->depth == DepthRule::kSurface && cm.parent >= 0) {
        const ComponentMesh& parent = base.components[static_cast<std::size_t>(cm.parent)];
        const Component* pc = sketches.character.find(parent.name);
        const double offset =
            decal_offset(sketches.character, *comp) -
            (pc->type == ComponentType::kClosed ? 0.0 : decal_offset(sketches.character, *pc));
        v = kept_on_parent(std::move(v), parent.mesh.triangles,
                           pose.vertices[static_cast<std::size_t>(cm.parent)], offset, view);
      }
    }
    pose.vertices.push_back(v);
    pose.fitted.push_back(fit);
    if (closed)
      for (const auto& t : cm.mesh.triangles) {
        std::array<Vector3d, 3> q;
        for (std::size_t k = 0; k < 3; ++k) q[k] = view_of(v[static_cast<std::size_t>(t[k])], view);
        occluders.triangles.push_back(q);
      }
  }
  return pose;
}

MirrorMap mirror_map(const BaseModel& base, const CharacterTemplate& character) {
  MirrorMap map;
  for (const ComponentMesh& cm : base.components) {
    const Component* c = character.find(cm.name);
    TOONFACE_CHECK(c != nullptr, "mirror_map(): a base model of this character");
    const int partner = c->mirror.empty() ? base.index_of(cm.name) : base.index_of(c->mirror);
    TOONFACE_CHECK(partner >= 0, "mirror_map(): the partner is built");
    const Mesh& other = base.components[static_cast<std::size_t>(partner)].mesh;
    std::vector<Attachment> on;
    for (const Vector3d& v : cm.mesh.vertices) on.push_back(attach(other, {-v.x(), v.y(), v.z()}));
    map.partner.push_back(partner);
    map.on_partner.push_back(std::move(on));
  }
  return map;
}

KeyPose mirrored_pose(const BaseModel& base, const MirrorMap& map, const KeyPose& pose) {
  KeyPose out{{pose.view.latitude_deg, -pose.view.longitude_deg}, {}, {}};
  for (std::size_t c = 0; c < base.components.size(); ++c) {
    const auto partner = static_cast<std::size_t>(map.partner[c]);
    const Mesh& mesh = base.components[partner].mesh;
    const auto& posed = pose.vertices[partner];
    std::vector<Vector3d> v;
    for (const Attachment& a : map.on_partner[c]) {
      const auto& t = mesh.triangles[static_cast<std::size_t>(a.triangle)];
      Vector3d p = Vector3d::Zero();
      for (std::size_t k = 0; k < 3; ++k) p += a.weights[k] * posed[static_cast<std::size_t>(t[k])];
      v.emplace_back(-p.x(), p.y(), p.z());
    }
    out.vertices.push_back(std::move(v));
    out.fitted.push_back(pose.fitted[partner]);
  }
  return out;
}

std::vector<StrokeReproduction> reproduction(const BaseModel& base, const KeyPose& pose,
                                             const std::vector<Stroke>& strokes,
                                             double px_per_unit) {
  std::vector<StrokeReproduction> out;
  for (const Stroke& s : strokes) {
    const int c = base.index_of(s.component);
    if (c < 0 || s.points.size() < 2) continue;
    const ComponentMesh& cm = base.components[static_cast<std::size_t>(c)];
    const auto& v = pose.vertices[static_cast<std::size_t>(c)];
    // The model's curve as segments in the view.
    std::vector<std::array<Point2, 2>> segments;
    const auto at = [&](int i) {
      const Vector3d q = view_of(v[static_cast<std::size_t>(i)], pose.view);
      return Point2{q.x(), q.y()};
    };
    if (loop_role(s.role)) {
      for (std::size_t k = 0; k < cm.boundary.size(); ++k)
        segments.push_back({at(cm.boundary[k]), at(cm.boundary[(k + 1) % cm.boundary.size()])});
    } else {
      for (const auto& e : contour_edges(Mesh{v, cm.mesh.triangles}, pose.view))
        segments.push_back({at(e[0]), at(e[1])});
    }
    if (segments.empty()) continue;
    std::vector<double> d;
    // The stroke to the curve, every 0.5 px along it.
    const std::size_t n = s.points.size(), edges = s.closed ? n : n - 1;
    const double step = 0.5 / px_per_unit;
    for (std::size_t e = 0; e < edges; ++e) {
      const Point2 a = s.points[e], b = s.points[(e + 1) % n];
      const int k =
          std::max(1, static_cast<int>(std::ceil(std::hypot(b.x - a.x, b.y - a.y) / step)));
      for (int j = 0; j < k; ++j) {
        const Point2 p{a.x + (b.x - a.x) * j / k, a.y + (b.y - a.y) * j / k};
        double best = std::numeric_limits<double>::infinity();
        for (const auto& seg : segments)
          best = std::min(best, closest_on_polyline({seg[0], seg[1]}, false, p)->distance);
        d.push_back(best * px_per_unit);
      }
    }
    // The curve to the stroke: each segment's ends and middle.
    for (const auto& seg : segments)
      for (const Point2 p :
           {seg[0], Point2{(seg[0].x + seg[1].x) / 2, (seg[0].y + seg[1].y) / 2}}) {
        const auto c2 = closest_on_polyline(s.points, s.closed, p);
        if (!s.closed && c2->at_end) continue;
        d.push_back(c2->distance * px_per_unit);
      }
    StrokeReproduction r{s.component + "." + s.role, 0, percentile(d, 0.95),
                         *std::max_element(d.begin(), d.end())};
    for (double x : d) r.mean_px += x / static_cast<double>(d.size());
    out.push_back(r);
  }
  return out;
}

int folded_triangles(const BaseModel& base, const KeyPose& pose) {
  int folded = 0;
  for (std::size_t c = 0; c < base.components.size(); ++c) {
    if (!pose.fitted[c]) continue;
    const Mesh& m = base.components[c].mesh;
    const auto& v = pose.vertices[c];
    for (const auto& t : m.triangles) {
      const auto normal = [&](const std::vector<Vector3d>& p) {
        return (p[static_cast<std::size_t>(t[1])] - p[static_cast<std::size_t>(t[0])])
            .cross(p[static_cast<std::size_t>(t[2])] - p[static_cast<std::size_t>(t[0])]);
      };
      folded += normal(m.vertices).dot(normal(v)) <= 0;
    }
  }
  return folded;
}

}  // namespace toonface::vdfes
