#include "avatar/vdfes/build/base_model.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <map>

#include "avatar/vdfes/build/extrude.hpp"
#include "avatar/vdfes/build/feature_curves.hpp"
#include "avatar/vdfes/build/patch.hpp"
#include "common/check.hpp"

namespace toonface::vdfes {
namespace {

using Eigen::Vector3d;

// The closest point of triangle abc to p, as barycentric weights (Ericson,
// Real-Time Collision Detection, 5.1.5).
std::array<double, 3> closest_weights(const Vector3d& p, const Vector3d& a, const Vector3d& b,
                                      const Vector3d& c) {
  const Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const double denom = 1 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {1 - v - w, v, w};
}

Mesh mirror_mesh(const Mesh& m) {
  Mesh out = m;
  for (auto& v : out.vertices) v.x() = -v.x();
  for (auto& t : out.triangles) std::swap(t[1], t[2]);  // mirrored, it would face inward
  return out;
}

}  // namespace

int BaseModel::index_of(const std::string& name) const {
  for (std::size_t i = 0; i < components.size(); ++i)
    if (components[i].name == name) return static_cast<int>(i);
  return -1;
}

Attachment attach(const Mesh& parent, const Vector3d& p) {
  TOONFACE_CHECK(!parent.triangles.empty(), "attach(): a parent with triangles");
  Attachment best;
  best.gap = std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t < parent.triangles.size(); ++t) {
    const auto& tri = parent.triangles[t];
    const Vector3d& a = parent.vertices[static_cast<std::size_t>(tri[0])];
    const Vector3d& b = parent.vertices[static_cast<std::size_t>(tri[1])];
    const Vector3d& c = parent.vertices[static_cast<std::size_t>(tri[2])];
    // A cheap bound first: no point of the triangle is nearer than its
    // nearest vertex less its longest edge.
    const double near = std::min({(a - p).norm(), (b - p).norm(), (c - p).norm()});
    const double edge = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    if (near - edge > best.gap) continue;
    const auto w = closest_weights(p, a, b, c);
    const double d = (w[0] * a + w[1] * b + w[2] * c - p).norm();
    if (d < best.gap) best = {static_cast<int>(t), w, d};
  }
  return best;
}

Vector3d carried(const Attachment& a, const Mesh& parent_rest,
                 const std::vector<Vector3d>& parent_moved) {
  TOONFACE_CHECK(
      a.triangle >= 0 && static_cast<std::size_t>(a.triangle) < parent_rest.triangles.size(),
      "carried(): an attachment to a triangle of the parent");
  Vector3d d = Vector3d::Zero();
  const auto& tri = parent_rest.triangles[static_cast<std::size_t>(a.triangle)];
  for (std::size_t k = 0; k < 3; ++k) {
    const auto v = static_cast<std::size_t>(tri[k]);
    d += a.weights[k] * (parent_moved[v] - parent_rest.vertices[v]);
  }
  return d;
}

Result<BaseModel> build_base_model(const Sketches& sketches) {
  const CharacterTemplate& character = sketches.character;
  BaseModel model;
  std::map<std::string, Mesh> closed;
  for (const Component& c : character.components) {
    if (c.type != ComponentType::kClosed) continue;
    auto built = build_closed_component(sketches, c.name);
    if (!built.ok()) return built.error();
    closed[c.name] = std::move(built->fitted);
  }
  auto curves = feature_curves(sketches, closed);
  if (!curves.ok()) return curves.error();
  const auto curve = [&](const std::string& key) -> const FeatureCurve* {
    const auto it = curves->find(key);
    return it == curves->end() ? nullptr : &it->second;
  };
  // The nearest closed ancestor.
  const auto ground = [&](const Component& comp) -> const Mesh* {
    const Component* a = &comp;
    while (a->type != ComponentType::kClosed && !a->parent.empty()) a = character.find(a->parent);
    const auto it = closed.find(a->name);
    return it == closed.end() ? nullptr : &it->second;
  };

  // Every surface but the mirrored ones, then those (a partner may come later
  // in the template), then the model in the template's order.
  // Of a symmetric character's mirror pair, the one the side view draws is
  // built and the other is its mirror image, so the two pair vertex for
  // vertex (a left action shape is its right one mirrored).
  const SketchView* side = sketches.sets.front().at({0, 90});
  const auto at_side = [&](const std::string& name) {
    if (!side) return false;
    for (const Stroke& s : side->strokes)
      if (s.component == name) return true;
    return false;
  };
  const auto mirrored_from_partner = [&](const Component& c) {
    if (c.depth == DepthRule::kMirror) return true;
    return character.symmetric && !c.mirror.empty() && at_side(c.mirror) && !at_side(c.name);
  };
  std::map<std::string, Mesh> meshes;
  for (const Component& c : character.components) {
    const std::string who = "component '" + c.name + "': ";
    if (c.type == ComponentType::kClosed) {
      meshes[c.name] = closed.at(c.name);
    } else if (mirrored_from_partner(c)) {
      continue;
    } else if (c.type == ComponentType::kPatch) {
      const FeatureCurve* outline = curve(c.name + ".outline");
      if (!outline) return Error{who + "no outline to build its patch in"};
      DepthOnParent on_parent;
      const Mesh* surface = ground(c);
      if (c.depth == DepthRule::kSurface && surface) {
        const double offset = decal_offset(character, c);
        on_parent = [surface, offset](double x, double y) -> std::optional<double> {
          const auto z = decal_depth(*surface, {x, y});
          if (!z) return std::nullopt;
          return *z + offset;
        };
      }
      auto patch = patch_inside(outline->points, {}, on_parent);
      if (!patch.ok()) return Error{who + patch.error().message};
      meshes[c.name] = std::move(patch).value();
    } else if (c.type == ComponentType::kExtrude) {
      const FeatureCurve* base = curve(c.name + ".base");
      const FeatureCurve* profile = curve(c.name + ".profile");
      const Mesh* surface = ground(c);
      if (!base || !profile || !surface)
        return Error{who + "an extrusion needs a base, a profile and a parent"};
      auto nose = extrude_from_profile(base->points, profile->points, *surface);
      if (!nose.ok()) return Error{who + nose.error().message};
      meshes[c.name] = std::move(nose).value();
    } else {
      return Error{who + "a curve component is not built yet"};
    }
  }
  for (const Component& c : character.components) {
    if (c.type == ComponentType::kClosed || !mirrored_from_partner(c)) continue;
    const auto partner = meshes.find(c.mirror);
    if (partner == meshes.end())
      return Error{"component '" + c.name + "': its mirror '" + c.mirror + "' is not built"};
    meshes[c.name] = mirror_mesh(partner->second);
  }
  for (const Component& c : character.components) {
    ComponentMesh cm;
    cm.name = c.name;
    cm.parent = c.parent.empty() ? -1 : model.index_of(c.parent);
    cm.mesh = std::move(meshes.at(c.name));
    if (c.type != ComponentType::kClosed) {
      const auto loops = boundary_loops(cm.mesh);
      if (loops.size() != 1)
        return Error{"component '" + c.name + "': its surface is not one disc"};
      cm.boundary = loops.front();
    }
    if (cm.parent >= 0) {
      const Mesh& parent = model.components[static_cast<std::size_t>(cm.parent)].mesh;
      for (const Vector3d& v : cm.mesh.vertices) cm.attachment.push_back(attach(parent, v));
    }
    model.components.push_back(std::move(cm));
  }
  return model;
}

}  // namespace toonface::vdfes
