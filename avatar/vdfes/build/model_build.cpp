#include "avatar/vdfes/build/model_build.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>

#include "avatar/vdfes/build/base_model.hpp"
#include "avatar/vdfes/build/key_deformation.hpp"
#include "common/file_read.hpp"
#include "common/stopwatch.hpp"

namespace toonface::vdfes {
namespace {

std::vector<float> flattened(const KeyPose& pose) {
  std::vector<float> out;
  for (const auto& component : pose.vertices)
    for (const Eigen::Vector3d& v : component)
      for (int k = 0; k < 3; ++k) out.push_back(static_cast<float>(v[k]));
  return out;
}

// The action's displacement of each vertex of `changed` at one view.
using Displacement = std::map<int, std::vector<Eigen::Vector3d>>;  // by component

}  // namespace

Result<std::vector<KeyPose>> key_poses(const BaseModel& base, const Sketches& sketches,
                                       ModelBuildReport* report) {
  const CharacterTemplate& character = sketches.character;
  // The drawn keys, then (a symmetric character) the mirrored ones from them.
  const SketchSet& neutral = sketches.sets.front();
  std::map<std::pair<double, double>, KeyPose> neutral_keys;
  std::optional<MirrorMap> mirror;
  for (const double lat : character.latitudes_deg)
    for (const double lon : character.longitudes_deg) {
      if (character.symmetric && lon < 0) continue;
      const View view{lat, lon};
      const auto strokes = strokes_at(sketches, neutral, view);
      if (strokes.empty())
        return Error{"set 'neutral': no drawing at lat=" + std::to_string(lat) +
                     " lon=" + std::to_string(lon)};
      const Stopwatch key_timer;
      KeyPose pose = key_deformation(base, sketches, strokes, view);
      if (report) report->key_ms.push_back(key_timer.elapsed_ms());
      neutral_keys.emplace(std::pair{lat, lon}, std::move(pose));
    }
  if (character.symmetric) {
    mirror = mirror_map(base, character);
    // A longitude-0 key is its own mirror image: it and its mirror averaged
    // (what the drawing and the meshes have of asymmetry goes).
    for (const double lat : character.latitudes_deg) {
      if (!neutral_keys.contains({lat, 0.0})) continue;
      KeyPose& front = neutral_keys.at({lat, 0.0});
      const KeyPose flipped = mirrored_pose(base, *mirror, front);
      for (std::size_t c = 0; c < front.vertices.size(); ++c)
        for (std::size_t i = 0; i < front.vertices[c].size(); ++i)
          front.vertices[c][i] = 0.5 * (front.vertices[c][i] + flipped.vertices[c][i]);
    }
    for (const double lat : character.latitudes_deg)
      for (const double lon : character.longitudes_deg)
        if (lon < 0)
          neutral_keys.emplace(std::pair{lat, lon},
                               mirrored_pose(base, *mirror, neutral_keys.at({lat, -lon})));
  }
  std::vector<KeyPose> out;
  for (const double lat : character.latitudes_deg)
    for (const double lon : character.longitudes_deg) out.push_back(neutral_keys.at({lat, lon}));
  return out;
}

Result<Model> build_model(const Sketches& sketches,
                          std::vector<std::pair<std::string, std::string>> provenance,
                          ModelBuildReport* report) {
  const CharacterTemplate& character = sketches.character;
  ModelBuildReport local;
  ModelBuildReport& r = report ? *report : local;
  r = {};
  const Stopwatch base_timer;
  auto base = build_base_model(sketches);
  if (!base.ok()) return base.error();
  r.base_ms = base_timer.elapsed_ms();

  Model m;
  m.character = character.name;
  m.latitudes_deg = character.latitudes_deg;
  m.longitudes_deg = character.longitudes_deg;
  m.provenance = std::move(provenance);
  for (const ComponentMesh& cm : base->components) {
    const Component* c = character.find(cm.name);
    ModelComponent mc;
    mc.name = cm.name;
    mc.parent = cm.parent;
    for (std::size_t k = 0; k < 3; ++k) mc.colour[k] = static_cast<float>(c->colour[k]);
    mc.closed = c->type == ComponentType::kClosed;
    mc.contours = mc.closed || c->type == ComponentType::kExtrude;
    mc.gaze = c->gaze && cm.parent >= 0;
    mc.first_vertex = m.vertex_count;
    mc.vertex_count = static_cast<int>(cm.mesh.vertices.size());
    for (const auto& t : cm.mesh.triangles)
      mc.triangles.push_back(
          {t[0] + mc.first_vertex, t[1] + mc.first_vertex, t[2] + mc.first_vertex});
    for (int v : cm.boundary) mc.boundary.push_back(v + mc.first_vertex);
    m.vertex_count += mc.vertex_count;
    m.components.push_back(std::move(mc));
  }

  auto keys = key_poses(*base, sketches, &r);
  if (!keys.ok()) return keys.error();
  std::map<std::pair<double, double>, KeyPose> neutral_keys;
  for (KeyPose& k : *keys) {
    m.keys.push_back(flattened(k));
    neutral_keys.emplace(std::pair{k.view.latitude_deg, k.view.longitude_deg}, std::move(k));
  }
  const SketchSet& neutral = sketches.sets.front();

  // The action shapes, drawn at the front and the side.
  for (std::size_t s = 1; s < sketches.sets.size(); ++s) {
    const ExpressionSet& set = character.sets[s];
    const SketchSet& drawn = sketches.sets[s];
    if (set.changes.empty())
      return Error{"set '" + set.name + "': an action set lists the components it changes"};
    std::vector<int> changed;
    for (const std::string& name : set.changes) changed.push_back(base->index_of(name));
    std::sort(changed.begin(), changed.end());
    const Stopwatch action_timer;
    std::map<double, Displacement> at;  // by longitude: 0 and 90
    for (const View view : {View{0, 0}, View{0, 90}}) {
      std::vector<Stroke> strokes;
      for (const Stroke& st : strokes_at(sketches, neutral, view))
        if (std::find(set.changes.begin(), set.changes.end(), st.component) == set.changes.end())
          strokes.push_back(st);
      for (const Stroke& st : strokes_at(sketches, drawn, view)) strokes.push_back(st);
      const KeyPose pose = key_deformation(*base, sketches, strokes, view);
      const KeyPose& rest = neutral_keys.at({0.0, view.longitude_deg});
      Displacement d;
      for (int c : changed) {
        auto& out = d[c];
        const auto& a = pose.vertices[static_cast<std::size_t>(c)];
        const auto& b = rest.vertices[static_cast<std::size_t>(c)];
        for (std::size_t i = 0; i < a.size(); ++i) out.push_back(a[i] - b[i]);
      }
      at[view.longitude_deg] = std::move(d);
    }
    r.action_ms.push_back(action_timer.elapsed_ms());
    const auto displacement = [&](int c, std::size_t i, double lon) {
      const double w = std::min(1.0, std::abs(lon) / 90);
      return Eigen::Vector3d((1 - w) * at.at(0)[c][i] + w * at.at(90)[c][i]);
    };
    ModelAction action{set.name, changed, {}, {}};
    for (int c : changed)
      for (int v = 0; v < m.components[static_cast<std::size_t>(c)].vertex_count; ++v)
        action.vertices.push_back(m.components[static_cast<std::size_t>(c)].first_vertex + v);
    // The blend depends on the longitude alone: each latitude holds the same.
    for ([[maybe_unused]] const double lat : m.latitudes_deg)
      for (const double lon : m.longitudes_deg) {
        std::vector<float> o;
        for (int c : changed)
          for (std::size_t i = 0; i < at.at(0)[c].size(); ++i)
            for (int k = 0; k < 3; ++k) o.push_back(static_cast<float>(displacement(c, i, lon)[k]));
        action.offsets.push_back(std::move(o));
      }
    // Its mirror image on the other side.
    bool paired = character.symmetric && set.name.ends_with("_r");
    for (const std::string& name : set.changes)
      paired = paired && !character.find(name)->mirror.empty();
    if (paired) {
      ModelAction mirror{set.name.substr(0, set.name.size() - 2) + "_l", {}, {}, {}};
      std::vector<std::pair<int, int>> partner;  // (left, right), by the left's index
      for (int c : changed)
        partner.emplace_back(
            base->index_of(
                character.find(base->components[static_cast<std::size_t>(c)].name)->mirror),
            c);
      std::sort(partner.begin(), partner.end());
      for (const auto& [l, rgt] : partner) {
        mirror.components.push_back(l);
        if (m.components[static_cast<std::size_t>(l)].vertex_count !=
            m.components[static_cast<std::size_t>(rgt)].vertex_count)
          return Error{"set '" + set.name + "': '" +
                       m.components[static_cast<std::size_t>(l)].name +
                       "' is not its partner's mirror (vertex counts differ)"};
        for (int v = 0; v < m.components[static_cast<std::size_t>(l)].vertex_count; ++v)
          mirror.vertices.push_back(m.components[static_cast<std::size_t>(l)].first_vertex + v);
      }
      for ([[maybe_unused]] const double lat : m.latitudes_deg)
        for (const double lon : m.longitudes_deg) {
          std::vector<float> o;
          for (const auto& [l, rgt] : partner)
            for (std::size_t i = 0; i < at.at(0)[rgt].size(); ++i) {
              const Eigen::Vector3d d = displacement(rgt, i, -lon);
              o.push_back(static_cast<float>(-d.x()));
              o.push_back(static_cast<float>(d.y()));
              o.push_back(static_cast<float>(d.z()));
            }
          mirror.offsets.push_back(std::move(o));
        }
      m.actions.push_back(std::move(action));
      m.actions.push_back(std::move(mirror));
    } else {
      m.actions.push_back(std::move(action));
    }
  }
  return m;
}

Result<Model> build_model(const std::string& folder, ModelBuildReport* report) {
  auto sketches = read_sketches(folder);
  if (!sketches.ok()) return sketches.error();
  std::vector<std::pair<std::string, std::string>> provenance;
  std::vector<std::string> files{"template.json"};
  for (const ExpressionSet& set : sketches->character.sets) files.push_back(set.svg);
  for (const std::string& file : files) {
    const std::string path = (std::filesystem::path(folder) / file).string();
    auto bytes = read_regular_file(path, kMaxRigBytes, "sketch file");
    if (!bytes.ok()) return bytes.error();
    provenance.emplace_back(file, fnv1a64_hex(*bytes));
  }
  return build_model(*sketches, std::move(provenance), report);
}

}  // namespace toonface::vdfes
