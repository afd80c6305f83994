#include "avatar/vdfes/build/mesh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "avatar/vdfes/view.hpp"
#include "common/check.hpp"

namespace toonface::vdfes {

Eigen::Vector3d view_of(const Eigen::Vector3d& p, View v) {
  const Point3 q = to_view({p.x(), p.y(), p.z()}, v.latitude_deg, v.longitude_deg);
  return {q.x, q.y, q.z};
}

Eigen::Vector3d world_of(const Eigen::Vector3d& q, View v) {
  const Point3 p = from_view({q.x(), q.y(), q.z()}, v.latitude_deg, v.longitude_deg);
  return {p.x, p.y, p.z};
}

Eigen::SparseMatrix<double> uniform_laplacian(const Mesh& mesh) {
  const int n = static_cast<int>(mesh.vertices.size());
  std::vector<std::set<int>> neighbours(static_cast<std::size_t>(n));
  for (const auto& t : mesh.triangles)
    for (std::size_t k = 0; k < 3; ++k) {
      neighbours[static_cast<std::size_t>(t[k])].insert(t[(k + 1) % 3]);
      neighbours[static_cast<std::size_t>(t[(k + 1) % 3])].insert(t[k]);
    }
  std::vector<Eigen::Triplet<double>> entries;
  for (int i = 0; i < n; ++i) {
    const auto& nb = neighbours[static_cast<std::size_t>(i)];
    entries.emplace_back(i, i, 1.0);
    for (int j : nb) entries.emplace_back(i, j, -1.0 / static_cast<double>(nb.size()));
  }
  Eigen::SparseMatrix<double> d(n, n);
  d.setFromTriplets(entries.begin(), entries.end());
  return d;
}

std::vector<std::array<int, 2>> contour_edges(const Mesh& mesh, View view) {
  std::vector<Eigen::Vector3d> q;
  for (const Eigen::Vector3d& v : mesh.vertices) q.push_back(view_of(v, view));
  std::map<std::pair<int, int>, std::vector<double>> edge_faces;
  for (const auto& t : mesh.triangles) {
    const double nz =
        (q[static_cast<std::size_t>(t[1])] - q[static_cast<std::size_t>(t[0])])
            .cross(q[static_cast<std::size_t>(t[2])] - q[static_cast<std::size_t>(t[0])])
            .z();
    for (std::size_t k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      edge_faces[{std::min(a, b), std::max(a, b)}].push_back(nz);
    }
  }
  std::vector<std::array<int, 2>> out;
  for (const auto& [edge, nz] : edge_faces)
    if (nz.size() == 2 && nz[0] * nz[1] <= 0) out.push_back({edge.first, edge.second});
  return out;
}

std::vector<int> contour_vertices(const Mesh& mesh, View view) {
  std::set<int> out;
  for (const auto& e : contour_edges(mesh, view)) out.insert(e[0]), out.insert(e[1]);
  return {out.begin(), out.end()};
}

std::optional<Closest> closest_on_polyline(const std::vector<Point2>& line, bool closed, Point2 p) {
  if (line.size() < 2) return std::nullopt;
  const std::size_t segments = closed ? line.size() : line.size() - 1;
  std::optional<Closest> best;
  for (std::size_t e = 0; e < segments; ++e) {
    const Point2 a = line[e], b = line[(e + 1) % line.size()];
    const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
    const double t =
        len2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0) : 0.0;
    const Point2 c{a.x + dx * t, a.y + dy * t};
    const double d = std::hypot(c.x - p.x, c.y - p.y);
    if (!best || d < best->distance) {
      const bool end = !closed && ((e == 0 && t <= 0) || (e + 1 == segments && t >= 1));
      best = Closest{c, d, end};
    }
  }
  return best;
}

LaplacianFit::LaplacianFit(const Mesh& mesh)
    : n_(static_cast<int>(mesh.vertices.size())), du_(uniform_laplacian(mesh)) {
  dtd_ = du_.transpose() * du_;
}

std::vector<Eigen::Vector3d> LaplacianFit::solve(const std::vector<Eigen::Vector3d>& detail_of,
                                                 double wl, const std::vector<Pull>& pulls,
                                                 const std::vector<Eigen::Vector3d>& keep_at,
                                                 double keep) {
  TOONFACE_CHECK(static_cast<int>(detail_of.size()) == n_ && static_cast<int>(keep_at.size()) == n_,
                 "LaplacianFit::solve(): one position per vertex");
  TOONFACE_CHECK(keep > 0, "LaplacianFit::solve(): keep > 0 (positive definite)");
  Eigen::MatrixXd r(n_, 3), k(n_, 3);
  for (int i = 0; i < n_; ++i) {
    r.row(i) = detail_of[static_cast<std::size_t>(i)].transpose();
    k.row(i) = keep_at[static_cast<std::size_t>(i)].transpose();
  }
  Eigen::MatrixXd rhs = wl * (dtd_ * r) + keep * k;
  std::vector<double> diagonal(static_cast<std::size_t>(n_), keep);
  for (const Pull& p : pulls) {
    TOONFACE_CHECK(p.vertex >= 0 && p.vertex < n_, "LaplacianFit::solve(): a pull off the mesh");
    diagonal[static_cast<std::size_t>(p.vertex)] += p.weight;
    rhs.row(p.vertex) += p.weight * p.target.transpose();
  }
  Eigen::SparseMatrix<double> a = dtd_;
  for (int i = 0; i < n_; ++i) a.coeffRef(i, i) += diagonal[static_cast<std::size_t>(i)];
  if (!analysed_) solver_.analyzePattern(a), analysed_ = true;
  solver_.factorize(a);
  TOONFACE_CHECK(solver_.info() == Eigen::Success, "LaplacianFit::solve(): the system is not SPD");
  const Eigen::MatrixXd v = solver_.solve(rhs);
  std::vector<Eigen::Vector3d> out(static_cast<std::size_t>(n_));
  for (int i = 0; i < n_; ++i) out[static_cast<std::size_t>(i)] = v.row(i).transpose();
  return out;
}

}  // namespace toonface::vdfes
