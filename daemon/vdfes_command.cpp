#include "daemon/vdfes_command.hpp"

#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>

#include "avatar/vdfes/build/closed_surface.hpp"
#include "avatar/vdfes/build/feature_curves.hpp"
#include "avatar/vdfes/build/patch.hpp"
#include "avatar/vdfes/build/sketch.hpp"
#include "avatar/vdfes/build/truth.hpp"
#include "common/stopwatch.hpp"
#include "daemon/commands.hpp"
#include "daemon/logging.hpp"

namespace toonface::daemon {
namespace {

// The character's sketches, or nullopt after printing why they do not read.
std::optional<vdfes::Sketches> sketches_or_report(const std::string& folder) {
  auto sketches = vdfes::read_sketches(folder);
  if (!sketches.ok()) {
    print_error(sketches.error().message);
    return std::nullopt;
  }
  return std::move(sketches).value();
}

}  // namespace

int run_vdfes_sketches(const VdfesSketchesArgs& args) {
  const auto sketches = sketches_or_report(args.folder);
  if (!sketches) return kExitFailure;
  const vdfes::CharacterTemplate& c = sketches->character;
  std::printf("%s: %zu components, %zu sets, grid %zu latitudes x %zu longitudes%s\n",
              c.name.c_str(), c.components.size(), c.sets.size(), c.latitudes_deg.size(),
              c.longitudes_deg.size(), c.symmetric ? " (symmetric: longitudes >= 0 drawn)" : "");
  for (const vdfes::SketchSet& set : sketches->sets) {
    std::printf("  set %s:\n", set.name.c_str());
    for (const vdfes::SketchView& v : set.views) {
      std::size_t points = 0;
      for (const vdfes::Stroke& s : v.strokes) points += s.points.size();
      std::printf("    %-16s %3zu strokes, %5zu points\n", v.layer.c_str(), v.strokes.size(),
                  points);
    }
  }
  return kExitOk;
}

int run_vdfes_check(const VdfesCheckArgs& args) {
  const auto sketches = sketches_or_report(args.folder);
  if (!sketches) return kExitFailure;
  const vdfes::CharacterTemplate& c = sketches->character;
  const double px = vdfes::measure_px_per_unit(c);
  nlohmann::ordered_json out;
  out["character"] = c.name;
  out["px_per_unit"] = px;
  std::map<std::string, vdfes::Mesh> closed;
  for (const vdfes::Component& comp : c.components) {
    if (comp.type != vdfes::ComponentType::kClosed) continue;
    const Stopwatch timer;
    auto built = vdfes::build_closed_component(*sketches, comp.name);
    if (!built.ok()) {
      print_error(args.folder + ": " + built.error().message);
      return kExitFailure;
    }
    const double total_ms = timer.elapsed_ms();
    const vdfes::Mesh* rough = &built->rough;
    const vdfes::Mesh& fitted = built->fitted;
    const vdfes::FitReport& report = built->report;
    nlohmann::ordered_json j;
    j["vertices"] = rough->vertices.size();
    j["triangles"] = rough->triangles.size();
    j["build_ms"] = total_ms;
    j["constrained_per_iteration"] = report.constrained;
    for (const vdfes::DrawnSilhouette& d : built->drawn) {
      char view[48];
      std::snprintf(view, sizeof view, "lat=%g lon=%g", d.view.latitude_deg, d.view.longitude_deg);
      j["silhouette_iou"][view] = {{"rough", vdfes::silhouette_iou(*rough, d, px)},
                                   {"fitted", vdfes::silhouette_iou(fitted, d, px)}};
    }
    out["closed"][comp.name] = j;
    closed[comp.name] = fitted;
  }

  // The features' boundaries in 3D, against the character's 3D truth when
  // its folder has one (a scripted character's truth.json).
  auto curves = vdfes::feature_curves(*sketches, closed);
  if (!curves.ok()) {
    print_error(args.folder + ": " + curves.error().message);
    return kExitFailure;
  }
  std::map<std::string, std::vector<Eigen::Vector3d>> truth;
  const std::string truth_path = (std::filesystem::path(args.folder) / "truth.json").string();
  if (std::filesystem::exists(truth_path)) {
    auto t = vdfes::read_truth(truth_path, "neutral", {0, 0});
    if (!t.ok()) {
      print_error(t.error().message);
      return kExitFailure;
    }
    truth = std::move(t).value();
  }
  for (const auto& [name, curve] : *curves) {
    nlohmann::ordered_json j;
    j["points"] = curve.points.size();
    if (const auto it = truth.find(name); it != truth.end()) {
      const vdfes::CurveError e = vdfes::curve_error(it->second, curve.points, curve.closed, px);
      j["truth_mean_px"] = e.mean_px;
      j["truth_max_px"] = e.max_px;
    }
    if (curve.closed && !name.ends_with(".base")) {  // a patch (the nose's base is extruded)
      auto patch = vdfes::patch_inside(curve.points, {});
      if (!patch.ok()) {
        print_error(args.folder + ": " + name + ": " + patch.error().message);
        return kExitFailure;
      }
      j["patch"] = {{"vertices", patch->vertices.size()},
                    {"triangles", patch->triangles.size()},
                    {"smallest_angle_deg", vdfes::smallest_angle_deg(*patch)}};
    }
    out["features"][name] = j;
  }
  std::printf("%s\n", out.dump(1).c_str());
  return kExitOk;
}

}  // namespace toonface::daemon
