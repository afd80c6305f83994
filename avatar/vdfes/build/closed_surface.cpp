#include "avatar/vdfes/build/closed_surface.hpp"

#include <Eigen/Geometry>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <set>

#include "avatar/vdfes/build/sketch.hpp"
#include "avatar/vdfes/view.hpp"
#include "common/check.hpp"

namespace toonface::vdfes {
namespace {

using Eigen::Vector3d;

// The outermost crossings of the loop with the horizontal line at y.
std::optional<std::pair<double, double>> crossings(const std::vector<Point2>& loop, double y) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  int found = 0;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const Point2 a = loop[i], b = loop[(i + 1) % loop.size()];
    if ((a.y - y) * (b.y - y) > 0 || a.y == b.y) continue;
    const double t = (y - a.y) / (b.y - a.y);
    const double x = a.x + (b.x - a.x) * t;
    lo = std::min(lo, x), hi = std::max(hi, x);
    ++found;
  }
  if (found < 2 || hi - lo <= 0) return std::nullopt;
  return std::pair{lo, hi};
}

}  // namespace

std::vector<DrawnSilhouette> neutral_silhouettes(const Sketches& sketches,
                                                 const std::string& component) {
  std::vector<DrawnSilhouette> drawn;
  for (const SketchView& v : sketches.sets.front().views) {
    const Stroke* s = v.find(component, "silhouette");
    if (!s) continue;
    drawn.push_back({v.view, s->points});
    if (sketches.character.symmetric && v.view.longitude_deg != 0) {
      std::vector<Point2> mirrored;  // reversed: the loop keeps its winding
      for (auto it = s->points.rbegin(); it != s->points.rend(); ++it)
        mirrored.push_back({-it->x, it->y});
      drawn.push_back({{v.view.latitude_deg, -v.view.longitude_deg}, std::move(mirrored)});
    }
  }
  return drawn;
}

double measure_px_per_unit(const CharacterTemplate& character) {
  const Rect2 front = projected_box(character, {0, 0});
  return 480.0 / (front.y1 - front.y0);
}

Result<Mesh> inflate_quarter_ovals(const std::vector<Point2>& front,
                                   const std::vector<Point2>& side, int rings, int ring_points) {
  TOONFACE_CHECK(front.size() >= 3 && side.size() >= 3, "inflate_quarter_ovals(): loops needed");
  TOONFACE_CHECK(rings >= 2 && ring_points >= 8 && ring_points % 4 == 0,
                 "inflate_quarter_ovals(): rings >= 2, ring_points a multiple of 4 >= 8");
  const auto extent = [](const std::vector<Point2>& loop) {
    double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
    for (const Point2& p : loop)
      x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y),
      y1 = std::max(y1, p.y);
    return std::array<double, 4>{x0, x1, y0, y1};
  };
  const auto f = extent(front), s = extent(side);
  const double y_low = std::max(f[2], s[2]), y_high = std::min(f[3], s[3]);
  if (y_high <= y_low) return Error{"the front and side silhouettes share no height"};
  // The axis the quarter ovals turn about: the middle of each silhouette.
  // The side view (longitude 90) shows depth as -x.
  const double cx = (f[0] + f[1]) / 2, cz = -(s[0] + s[1]) / 2;
  Mesh mesh;
  mesh.vertices.emplace_back(cx, y_low, cz);  // the bottom pole
  const double mid = (y_low + y_high) / 2, half = (y_high - y_low) / 2;
  for (int k = 0; k < rings; ++k) {
    // Denser near the poles, where the silhouette turns fastest.
    const double y = mid - half * std::cos(std::numbers::pi * (k + 1) / (rings + 1));
    const auto across = crossings(front, y);
    const auto deep = crossings(side, y);
    if (!across || !deep)
      return Error{"a silhouette is not one blob: height " + std::to_string(y) +
                   " crosses it fewer than twice"};
    const double right = across->second - cx, left = cx - across->first;
    const double ahead = -deep->first - cz, behind = cz + deep->second;
    if (right <= 0 || left <= 0 || ahead <= 0 || behind <= 0)
      return Error{"a silhouette does not surround its axis at height " + std::to_string(y)};
    for (int j = 0; j < ring_points; ++j) {
      const double t = 2 * std::numbers::pi * j / ring_points;
      const double c = std::cos(t), sn = std::sin(t);
      mesh.vertices.emplace_back(cx + (c >= 0 ? right : left) * c, y,
                                 cz + (sn >= 0 ? ahead : behind) * sn);
    }
  }
  mesh.vertices.emplace_back(cx, y_high, cz);  // the top pole
  const int top = static_cast<int>(mesh.vertices.size()) - 1;
  const auto at = [&](int ring, int j) { return 1 + ring * ring_points + (j % ring_points); };
  for (int j = 0; j < ring_points; ++j) {
    mesh.triangles.push_back({0, at(0, j + 1), at(0, j)});
    mesh.triangles.push_back({top, at(rings - 1, j), at(rings - 1, j + 1)});
  }
  for (int k = 0; k + 1 < rings; ++k)
    for (int j = 0; j < ring_points; ++j) {
      mesh.triangles.push_back({at(k, j), at(k, j + 1), at(k + 1, j + 1)});
      mesh.triangles.push_back({at(k, j), at(k + 1, j + 1), at(k + 1, j)});
    }
  // Outward: the signed volume is positive.
  double volume = 0;
  for (const auto& t : mesh.triangles)
    volume += mesh.vertices[static_cast<std::size_t>(t[0])].dot(
        mesh.vertices[static_cast<std::size_t>(t[1])].cross(
            mesh.vertices[static_cast<std::size_t>(t[2])]));
  if (volume < 0)
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  return mesh;
}

Mesh fit_silhouettes(const Mesh& rough, const std::vector<DrawnSilhouette>& drawn,
                     const SolverWeights& weights, double px_per_unit, FitReport* report) {
  LaplacianFit fit(rough);
  constexpr double kKeep = 1e-4;  // |V - V_prev|^2: positive definite always
  Mesh out = rough;
  const int iterations = std::max(1, weights.iterations);
  if (report) *report = {iterations, {}};
  for (int it = 0; it < iterations; ++it) {
    // wl = 1 throughout (docs/vdfes.md): the design's wl rising from 0 let
    // the first iterations flatten the hair's cut into 16 folded triangles.
    const double wl = 1.0;
    std::vector<LaplacianFit::Pull> pulls;
    for (const DrawnSilhouette& d : drawn) {
      // Each contour vertex is pulled to the closest point of the drawn
      // loop, within 8 px (see docs/vdfes.md: the design matched samples to
      // vertices, which pulls a vertex along the outline when samples are
      // denser than the contour).
      for (int vi : contour_vertices(out, d.view)) {
        const Vector3d q = view_of(out.vertices[static_cast<std::size_t>(vi)], d.view);
        const auto c = closest_on_polyline(d.loop, true, {q.x(), q.y()});
        if (!c || c->distance * px_per_unit >= 8.0) continue;
        pulls.push_back(
            {vi, world_of({c->point.x, c->point.y, q.z()}, d.view), weights.constraint});
      }
    }
    out.vertices = fit.solve(rough.vertices, wl, pulls, out.vertices, kKeep);
    if (report) report->constrained.push_back(static_cast<int>(pulls.size()));
  }
  return out;
}

Result<ClosedBuild> build_closed_component(const Sketches& sketches, const std::string& component) {
  const SketchSet& neutral = sketches.sets.front();
  const Stroke* front = neutral.at({0, 0})->find(component, "silhouette");
  const Stroke* side = neutral.at({0, 90})->find(component, "silhouette");
  const Component* c = sketches.character.find(component);
  if (!front || !side || !c)
    return Error{"component '" + component + "': no front and side silhouettes"};
  auto rough = inflate_quarter_ovals(front->points, side->points, 24, 48);
  if (!rough.ok()) return Error{"component '" + component + "': " + rough.error().message};
  ClosedBuild out{std::move(rough).value(), {}, {}, neutral_silhouettes(sketches, component)};
  out.fitted = fit_silhouettes(out.rough, out.drawn, c->solver,
                               measure_px_per_unit(sketches.character), &out.report);
  return out;
}

double silhouette_iou(const Mesh& mesh, const DrawnSilhouette& drawn, double px_per_unit) {
  std::vector<cv::Point2d> projected;
  for (const Vector3d& p : mesh.vertices) {
    const Vector3d q = view_of(p, drawn.view);
    projected.emplace_back(q.x(), q.y());
  }
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  const auto grow = [&](double x, double y) {
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  };
  for (const auto& p : projected) grow(p.x, p.y);
  for (const Point2& p : drawn.loop) grow(p.x, p.y);
  const int margin = 4;
  const cv::Size size(static_cast<int>(std::ceil((x1 - x0) * px_per_unit)) + 2 * margin,
                      static_cast<int>(std::ceil((y1 - y0) * px_per_unit)) + 2 * margin);
  constexpr int kShift = 4;  // 1/16 px vertices
  const auto px = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround(((x - x0) * px_per_unit + margin) * 16)),
                     static_cast<int>(std::lround(((y1 - y) * px_per_unit + margin) * 16)));
  };
  cv::Mat model = cv::Mat::zeros(size, CV_8UC1), sketch = cv::Mat::zeros(size, CV_8UC1);
  for (const auto& t : mesh.triangles) {
    const cv::Point tri[3] = {px(projected[static_cast<std::size_t>(t[0])].x,
                                 projected[static_cast<std::size_t>(t[0])].y),
                              px(projected[static_cast<std::size_t>(t[1])].x,
                                 projected[static_cast<std::size_t>(t[1])].y),
                              px(projected[static_cast<std::size_t>(t[2])].x,
                                 projected[static_cast<std::size_t>(t[2])].y)};
    cv::fillConvexPoly(model, tri, 3, cv::Scalar(255), cv::LINE_8, kShift);
  }
  std::vector<cv::Point> loop;
  for (const Point2& p : drawn.loop) loop.push_back(px(p.x, p.y));
  cv::fillPoly(sketch, std::vector<std::vector<cv::Point>>{loop}, cv::Scalar(255), cv::LINE_8,
               kShift);
  cv::Mat both, either;
  cv::bitwise_and(model, sketch, both);
  cv::bitwise_or(model, sketch, either);
  const int u = cv::countNonZero(either);
  return u == 0 ? 0.0 : static_cast<double>(cv::countNonZero(both)) / u;
}

}  // namespace toonface::vdfes
