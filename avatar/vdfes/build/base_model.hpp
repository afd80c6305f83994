// A character's base model (design 2, "Base model"): every component's
// surface from the neutral sketches, one mesh each, and where each vertex
// hangs on its parent, so that a component can follow its parent where it
// is not drawn.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "avatar/vdfes/build/closed_surface.hpp"
#include "avatar/vdfes/build/mesh.hpp"
#include "avatar/vdfes/build/sketch.hpp"
#include "common/result.hpp"

namespace toonface::vdfes {

// Where a vertex hangs on its parent's surface: the parent's closest
// triangle and the barycentric weights of the closest point on it.
struct Attachment {
  int triangle = -1;
  std::array<double, 3> weights{};
  double gap = 0;  // the distance to that point, head units
};

struct ComponentMesh {
  std::string name;
  int parent = -1;  // an index into BaseModel::components, -1 for the root
  Mesh mesh;
  std::vector<int> boundary;           // a patch's boundary loop in order; empty when closed
  std::vector<Attachment> attachment;  // per vertex, on the parent's mesh; empty for the root
};

struct BaseModel {
  std::vector<ComponentMesh> components;  // the template's order: parents first

  int index_of(const std::string& name) const;  // -1 when absent
};

// The base model from the neutral set:
// - closed: inflated and fitted to the neutral silhouettes (eq. 1);
// - patch: patch_inside() its 3D boundary (feature_curves()), a decal's
//   interior on its nearest closed ancestor (0.01 head units out per level,
//   as its boundary);
// - extrude: extrude_from_profile() of its base and profile over the parent;
// - mirror (and, for a symmetric character, the partner the side view does
//   not draw: eye_l of eye_r): the mirror image of its partner's mesh (the
//   same vertex order, the triangles turned), so the two pair vertex for
//   vertex;
// and every vertex of a component with a parent attached to the parent's
// mesh. Errors name the component. Any thread.
Result<BaseModel> build_base_model(const Sketches& sketches);

// The closest point of the mesh to `p`, as an attachment. Requires a mesh
// with triangles.
Attachment attach(const Mesh& parent, const Eigen::Vector3d& p);

// The displacement the attachment carries: the barycentric mean of the
// parent's vertex displacements (`moved` minus `rest`, the parent's vertex
// lists).
Eigen::Vector3d carried(const Attachment& a, const Mesh& parent_rest,
                        const std::vector<Eigen::Vector3d>& parent_moved);

}  // namespace toonface::vdfes
