#include "daemon/vdfes_command.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>

#include "avatar/vdfes/build/base_model.hpp"
#include "avatar/vdfes/build/closed_surface.hpp"
#include "avatar/vdfes/build/feature_curves.hpp"
#include "avatar/vdfes/build/key_deformation.hpp"
#include "avatar/vdfes/build/model_build.hpp"
#include "avatar/vdfes/build/patch.hpp"
#include "avatar/vdfes/build/sketch.hpp"
#include "avatar/vdfes/build/truth.hpp"
#include "common/file_write.hpp"
#include "common/stats.hpp"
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
    out["features"][name] = j;
  }

  // The base model: every component's mesh, attached to its parent.
  const Stopwatch base_timer;
  auto base = vdfes::build_base_model(*sketches);
  if (!base.ok()) {
    print_error(args.folder + ": " + base.error().message);
    return kExitFailure;
  }
  out["base_model"]["build_ms"] = base_timer.elapsed_ms();
  for (const vdfes::ComponentMesh& cm : base->components) {
    double gap = 0;
    for (const vdfes::Attachment& a : cm.attachment) gap = std::max(gap, a.gap);
    out["base_model"]["components"][cm.name] = {
        {"vertices", cm.mesh.vertices.size()},
        {"triangles", cm.mesh.triangles.size()},
        {"smallest_angle_deg", vdfes::smallest_angle_deg(cm.mesh)},
        {"share_below_10_deg", vdfes::thin_share(cm.mesh, 10)},
        {"largest_gap_to_parent", gap}};
  }

  // The key deformations as the model holds them (drawn, or mirrored from
  // the drawn ones): per key view each stroke's two-way distance, the
  // undeformed base model's and the key's.
  vdfes::ModelBuildReport report;
  auto keys = vdfes::key_poses(*base, *sketches, &report);
  if (!keys.ok()) {
    print_error(args.folder + ": " + keys.error().message);
    return kExitFailure;
  }
  out["key_views_build_ms"] = report.key_ms;
  for (const vdfes::KeyPose& pose : *keys) {
    const vdfes::View view = pose.view;
    const auto strokes = vdfes::strokes_at(*sketches, sketches->sets.front(), view);
    const auto before = vdfes::reproduction(*base, vdfes::undeformed(*base, view), strokes, px);
    const auto after = vdfes::reproduction(*base, pose, strokes, px);
    char label[48];
    std::snprintf(label, sizeof label, "lat=%g lon=%g", view.latitude_deg, view.longitude_deg);
    nlohmann::ordered_json j;
    j["folded_triangles"] = vdfes::folded_triangles(*base, pose);
    for (std::size_t i = 0; i < after.size() && i < before.size(); ++i)
      j["strokes"][after[i].label] = {
          {"base_px", {before[i].mean_px, before[i].p95_px, before[i].max_px}},
          {"key_px", {after[i].mean_px, after[i].p95_px, after[i].max_px}}};
    out["key_views"][label] = j;
  }
  std::printf("%s\n", out.dump(1).c_str());
  return kExitOk;
}

int run_vdfes_build(const VdfesBuildArgs& args) {
  const Stopwatch timer;
  vdfes::ModelBuildReport report;
  auto model = vdfes::build_model(args.folder, &report);
  if (!model.ok()) {
    print_error(model.error().message);
    return kExitFailure;
  }
  std::string output = args.output;
  if (output.empty()) {
    const std::filesystem::path folder = std::filesystem::absolute(args.folder).lexically_normal();
    const std::filesystem::path name =
        folder.has_filename() ? folder.filename() : folder.parent_path().filename();
    output = (folder.parent_path() / (name.string() + ".vdfes")).string();
  }
  const std::string bytes = vdfes::serialize_model(*model);
  if (Status written = write_file_replacing(output, bytes, "VDFES model file"); !written) {
    print_error(written.error().message);
    return kExitFailure;
  }
  std::size_t triangles = 0;
  for (const auto& c : model->components) triangles += c.triangles.size();
  std::printf("%s: %s, %d vertices, %zu triangles, %zu key views, %zu actions, %zu bytes\n",
              output.c_str(), model->character.c_str(), model->vertex_count, triangles,
              model->keys.size(), model->actions.size(), bytes.size());
  std::printf(
      "build: base model %.0f ms; key view median %.0f ms (max %.0f); %zu action sets "
      "%.0f ms each (median); %.1f s in all\n",
      report.base_ms, median(report.key_ms),
      *std::max_element(report.key_ms.begin(), report.key_ms.end()), report.action_ms.size(),
      median(report.action_ms), timer.elapsed_ms() / 1000);
  return kExitOk;
}

}  // namespace toonface::daemon
