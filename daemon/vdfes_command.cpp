#include "daemon/vdfes_command.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "avatar/vdfes/build/closed_surface.hpp"
#include "avatar/vdfes/build/sketch.hpp"
#include "common/stopwatch.hpp"
#include "daemon/commands.hpp"
#include "daemon/logging.hpp"

namespace toonface::daemon {

int run_vdfes_sketches(const VdfesSketchesArgs& args) {
  auto sketches = vdfes::read_sketches(args.folder);
  if (!sketches.ok()) {
    print_error(sketches.error().message);
    return kExitFailure;
  }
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
  auto sketches = vdfes::read_sketches(args.folder);
  if (!sketches.ok()) {
    print_error(sketches.error().message);
    return kExitFailure;
  }
  const vdfes::CharacterTemplate& c = sketches->character;
  const vdfes::SketchSet& neutral = sketches->sets.front();
  const double px = vdfes::measure_px_per_unit(c);
  nlohmann::ordered_json out;
  out["character"] = c.name;
  out["px_per_unit"] = px;
  for (const vdfes::Component& comp : c.components) {
    if (comp.type != vdfes::ComponentType::kClosed) continue;
    const std::vector<vdfes::DrawnSilhouette> drawn =
        vdfes::neutral_silhouettes(*sketches, comp.name);
    const vdfes::Stroke* front = neutral.at({0, 0})->find(comp.name, "silhouette");
    const vdfes::Stroke* side = neutral.at({0, 90})->find(comp.name, "silhouette");
    const Stopwatch timer;
    auto rough = vdfes::inflate_quarter_ovals(front->points, side->points, 24, 48);
    if (!rough.ok()) {
      print_error(args.folder + ": component '" + comp.name + "': " + rough.error().message);
      return kExitFailure;
    }
    const double inflate_ms = timer.elapsed_ms();
    vdfes::FitReport report;
    const vdfes::Mesh fitted = vdfes::fit_silhouettes(*rough, drawn, comp.solver, px, &report);
    const double total_ms = timer.elapsed_ms();
    nlohmann::ordered_json j;
    j["vertices"] = rough->vertices.size();
    j["triangles"] = rough->triangles.size();
    j["build_ms"] = total_ms;
    j["inflate_ms"] = inflate_ms;
    j["constrained_per_iteration"] = report.constrained;
    for (const vdfes::DrawnSilhouette& d : drawn) {
      char view[48];
      std::snprintf(view, sizeof view, "lat=%g lon=%g", d.view.latitude_deg, d.view.longitude_deg);
      j["silhouette_iou"][view] = {{"rough", vdfes::silhouette_iou(*rough, d, px)},
                                   {"fitted", vdfes::silhouette_iou(fitted, d, px)}};
    }
    out["closed"][comp.name] = j;
  }
  std::printf("%s\n", out.dump(1).c_str());
  return kExitOk;
}

}  // namespace toonface::daemon
