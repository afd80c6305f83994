#include "avatar/vdfes/build/truth.hpp"

#include <cstdio>

#include "common/json_file.hpp"
#include "common/json_reader.hpp"

namespace toonface::vdfes {

Result<std::map<std::string, std::vector<Eigen::Vector3d>>> read_truth(const std::string& path,
                                                                       const std::string& set,
                                                                       View view) {
  auto j = read_json_file(path, kMaxJsonModelBytes, "truth file");
  if (!j.ok()) return j.error();
  if (Status s = check_format(*j, path, "toonface-vdfes-truth", 1); !s.ok()) return s.error();
  char name[64];
  std::snprintf(name, sizeof name, "lat=%g lon=%g", view.latitude_deg, view.longitude_deg);
  using namespace json_reader;
  return run_reading(path, [&] {
    const nlohmann::json& views = field(field(*j, "sets", path), set.c_str(), path + ": sets");
    const nlohmann::json& strokes = field(views, name, path + ": sets." + set);
    if (!strokes.is_array()) fail(path + ": sets." + set + "." + name + ": expected a list");
    std::map<std::string, std::vector<Eigen::Vector3d>> out;
    for (const nlohmann::json& stroke : strokes) {
      const std::string where = path + ": sets." + set + "." + name;
      const nlohmann::json& label = field(stroke, "stroke", where);
      if (!label.is_string()) fail(where + ": stroke: expected a label");
      std::vector<Eigen::Vector3d> points;
      for (const nlohmann::json& p : field(stroke, "points", where)) {
        if (!p.is_array() || p.size() != 3) fail(where + ": expected points [x, y, z]");
        points.emplace_back(number(p[0], where), number(p[1], where), number(p[2], where));
      }
      out[label.get<std::string>()] = std::move(points);
    }
    return out;
  });
}

}  // namespace toonface::vdfes
