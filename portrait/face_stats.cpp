#include "portrait/face_stats.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "common/check.hpp"
#include "common/json_file.hpp"

namespace toonface::portrait {
namespace {

Result<std::vector<double>> numbers(const nlohmann::json& j, std::size_t count,
                                    const std::string& where) {
  if (!j.is_array() || j.size() != count)
    return Error{where + ": expected " + std::to_string(count) + " numbers"};
  std::vector<double> out;
  for (const auto& v : j) {
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      return Error{where + ": expected " + std::to_string(count) + " numbers"};
    out.push_back(v.get<double>());
  }
  return out;
}

}  // namespace

Result<FaceStats> parse_face_stats(std::string_view json_text, const std::string& origin) {
  auto parsed = parse_json(json_text, origin);
  if (!parsed.ok()) return parsed.error();
  const nlohmann::json& j = parsed.value();
  if (const Status s = check_format(j, origin, kFaceStatsFormat, kFaceStatsVersion); !s.ok())
    return s.error();
  FaceStats stats;
  if (!j.contains("faces") || !j["faces"].is_number_integer() || j["faces"].get<long long>() < 1 ||
      j["faces"].get<long long>() > 10'000'000)
    return Error{origin + ": faces: expected a count of faces"};
  stats.faces = j["faces"].get<int>();
  if (j.contains("sources")) {
    if (!j["sources"].is_array()) return Error{origin + ": sources: expected a list of text"};
    for (const auto& s : j["sources"]) {
      if (!s.is_string()) return Error{origin + ": sources: expected a list of text"};
      stats.sources.push_back(s.get<std::string>());
    }
  }
  if (!j.contains("organs") || !j["organs"].is_object()) return Error{origin + ": organs: missing"};
  for (Organ organ : kOrgans) {
    const std::string name(organ_name(organ));
    const auto it = j["organs"].find(name);
    if (it == j["organs"].end()) return Error{origin + ": organs." + name + ": missing"};
    if (!it->is_object()) return Error{origin + ": organs." + name + ": expected an object"};
    const std::size_t count = descriptor_names(organ).size();
    // The names are checked too: a file made for other descriptors would
    // otherwise normalise the wrong values without a word.
    std::vector<std::string> expected(descriptor_names(organ).begin(),
                                      descriptor_names(organ).end());
    if (!it->contains("names") || (*it)["names"] != nlohmann::json(expected))
      return Error{origin + ": organs." + name + ".names: expected " +
                   nlohmann::json(expected).dump()};
    auto median = numbers(it->value("median", nlohmann::json()), count,
                          origin + ": organs." + name + ".median");
    if (!median.ok()) return median.error();
    auto scale = numbers(it->value("scale", nlohmann::json()), count,
                         origin + ": organs." + name + ".scale");
    if (!scale.ok()) return scale.error();
    for (double s : scale.value())
      if (!(s > 0)) return Error{origin + ": organs." + name + ".scale: every scale must be > 0"};
    stats.organs[static_cast<int>(organ)] = {std::move(median.value()), std::move(scale.value())};
  }
  return stats;
}

Result<FaceStats> load_face_stats(const std::string& path) {
  auto text = read_regular_file(path, kMaxJsonModelBytes, "face stats file");
  if (!text.ok()) return text.error();
  return parse_face_stats(text.value(), path);
}

std::string face_stats_json(const FaceStats& stats) {
  nlohmann::ordered_json j;
  j["format"] = kFaceStatsFormat;
  j["version"] = kFaceStatsVersion;
  j["faces"] = stats.faces;
  j["sources"] = stats.sources;
  auto round6 = [](const std::vector<double>& v) {
    std::vector<double> out;
    for (double x : v) out.push_back(std::round(x * 1e6) / 1e6);
    return out;
  };
  for (Organ organ : kOrgans) {
    const DescriptorSpread& s = stats.of(organ);
    nlohmann::ordered_json o;
    o["names"] =
        std::vector<std::string>(descriptor_names(organ).begin(), descriptor_names(organ).end());
    o["median"] = round6(s.median);
    o["scale"] = round6(s.scale);
    j["organs"][std::string(organ_name(organ))] = o;
  }
  return j.dump(1) + "\n";
}

std::vector<double> normalised(const DescriptorSpread& spread, const std::vector<double>& values) {
  TOONFACE_CHECK(values.size() == spread.median.size() && values.size() == spread.scale.size(),
                 "normalised(): descriptor count differs from the spread's");
  std::vector<double> z(values.size());
  for (std::size_t i = 0; i < values.size(); ++i)
    z[i] = (values[i] - spread.median[i]) / spread.scale[i];
  return z;
}

}  // namespace toonface::portrait
