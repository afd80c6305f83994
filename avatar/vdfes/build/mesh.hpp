// The builder's mesh vocabulary: a triangle mesh in head units, the view
// transforms on Eigen vectors, the mesh's contour at a view, and eqs. (1)
// and (2)'s Laplacian solve (design 1: one SPD system, the pattern analysed
// once and refactorised per iteration).
#pragma once

#include <Eigen/Core>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <array>
#include <optional>
#include <vector>

#include "avatar/vdfes/build/character.hpp"
#include "avatar/vdfes/build/svg.hpp"

namespace toonface::vdfes {

struct Mesh {
  std::vector<Eigen::Vector3d> vertices;      // head units
  std::vector<std::array<int, 3>> triangles;  // counter-clockwise seen from outside
};

// A head point in the view's frame (x, y the image plane, z toward the
// viewer) and back (avatar/vdfes/view.hpp).
Eigen::Vector3d view_of(const Eigen::Vector3d& p, View v);
Eigen::Vector3d world_of(const Eigen::Vector3d& q, View v);

// The uniform Laplacian: (Du V)_i = v_i - the mean of its neighbours.
Eigen::SparseMatrix<double> uniform_laplacian(const Mesh& mesh);

// The vertices on the contour at the view: on an edge whose two faces face
// opposite ways.
std::vector<int> contour_vertices(const Mesh& mesh, View view);
// ... and those edges, as vertex pairs.
std::vector<std::array<int, 2>> contour_edges(const Mesh& mesh, View view);

// The closest point to `p` of the polyline (closed when `closed`) and its
// distance; nullopt for fewer than 2 points.
struct Closest {
  Point2 point;
  double distance = 0;
  bool at_end = false;  // an open polyline's first or last point
};
std::optional<Closest> closest_on_polyline(const std::vector<Point2>& line, bool closed, Point2 p);

// Eqs. (1) and (2): V = argmin |Du V - wl Du R|^2 + sum_k w_k |v_k - p_k|^2
// + keep |V - K|^2 over one mesh's connectivity (keep > 0 keeps the system
// positive definite). One object per mesh; not thread-safe.
class LaplacianFit {
 public:
  explicit LaplacianFit(const Mesh& mesh);

  struct Pull {
    int vertex = 0;
    Eigen::Vector3d target;
    double weight = 0;
  };
  // Requires `detail_of` and `keep_at` of the mesh's vertex count.
  std::vector<Eigen::Vector3d> solve(const std::vector<Eigen::Vector3d>& detail_of, double wl,
                                     const std::vector<Pull>& pulls,
                                     const std::vector<Eigen::Vector3d>& keep_at, double keep);

 private:
  int n_ = 0;
  Eigen::SparseMatrix<double> du_, dtd_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver_;
  bool analysed_ = false;
};

}  // namespace toonface::vdfes
