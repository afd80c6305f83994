// A closed component's base surface (design 2, "Base model"; paper 000 eq.
// (1)): the rough mesh inflated from the front and side silhouettes as
// quarter ovals (Teddy), then fitted to every drawn view's silhouette by
// iterative Laplacian fitting.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "avatar/vdfes/build/character.hpp"
#include "avatar/vdfes/build/mesh.hpp"
#include "avatar/vdfes/build/sketch.hpp"
#include "avatar/vdfes/build/svg.hpp"
#include "common/result.hpp"

namespace toonface::vdfes {

// One drawn silhouette: the loop in the view's image plane (head units).
struct DrawnSilhouette {
  View view;
  std::vector<Point2> loop;
};

// A closed component's silhouettes in the neutral set: every drawn view's,
// and for a symmetric character the mirror image of each at the mirrored
// longitude (what the builder would see had those views been drawn).
std::vector<DrawnSilhouette> neutral_silhouettes(const Sketches& sketches,
                                                 const std::string& component);

// The measures' pixel scale: a 480 px frame height over the front view's
// projected bounding box height.
double measure_px_per_unit(const CharacterTemplate& character);

// The rough mesh: `rings` rings of `ring_points` points (a multiple of 4)
// between the poles, at heights denser near them; at each height the
// outermost crossings of the front loop (x) and of the side loop (depth)
// give four half-axes, one quarter ellipse each. Requires loops of >= 3
// points; errors when a height crosses one of them fewer than twice (a
// silhouette that is not one blob). Any thread.
Result<Mesh> inflate_quarter_ovals(const std::vector<Point2>& front,
                                   const std::vector<Point2>& side, int rings, int ring_points);

struct FitReport {
  int iterations = 0;
  std::vector<int> constrained;  // per iteration: the contour vertices pulled
};

// Eq. (1): Vs = argmin |Du V - wl Du Vr|^2 + wc |C V - P|^2 (+ 1e-4 |V - V_prev|^2,
// which keeps the system positive definite), iterated: per iteration and
// view each contour vertex (on an edge whose faces face opposite ways) is
// pulled in the image plane onto the closest point of the drawn silhouette
// within 8 px at `px_per_unit`, keeping its depth; wl = 1 (the rough mesh's
// detail kept). Any thread.
Mesh fit_silhouettes(const Mesh& rough, const std::vector<DrawnSilhouette>& drawn,
                     const SolverWeights& weights, double px_per_unit, FitReport* report = nullptr);

// A closed component's base surface from the neutral set: the rough mesh
// inflated from its front and side silhouettes (24 rings of 48 points) and
// fitted to every neutral silhouette (neutral_silhouettes()) with the
// template's solver weights. Errors name the component. Any thread.
struct ClosedBuild {
  Mesh rough;
  Mesh fitted;
  FitReport report;
  std::vector<DrawnSilhouette> drawn;  // what it was fitted to
};
Result<ClosedBuild> build_closed_component(const Sketches& sketches, const std::string& component);

// Intersection over union of the mesh's projection at the view and the
// drawn loop, rasterised at `px_per_unit`. Any thread.
double silhouette_iou(const Mesh& mesh, const DrawnSilhouette& drawn, double px_per_unit);

}  // namespace toonface::vdfes
