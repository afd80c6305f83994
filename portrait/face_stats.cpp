#include "portrait/face_stats.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <span>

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

// {"names": [...], "median": [...], "scale": [...]} under holder[name].
Result<DescriptorSpread> spread_at(const nlohmann::json& holder, const std::string& name,
                                   std::span<const std::string_view> names,
                                   const std::string& where) {
  const auto it = holder.find(name);
  if (it == holder.end()) return Error{where + ": missing"};
  if (!it->is_object()) return Error{where + ": expected an object"};
  // The names are checked too: a file made for other descriptors would
  // otherwise normalise the wrong values without a word.
  const std::vector<std::string> expected(names.begin(), names.end());
  if (!it->contains("names") || (*it)["names"] != nlohmann::json(expected))
    return Error{where + ".names: expected " + nlohmann::json(expected).dump()};
  auto median = numbers(it->value("median", nlohmann::json()), names.size(), where + ".median");
  if (!median.ok()) return median.error();
  auto scale = numbers(it->value("scale", nlohmann::json()), names.size(), where + ".scale");
  if (!scale.ok()) return scale.error();
  for (double s : scale.value())
    if (!(s > 0)) return Error{where + ".scale: every scale must be > 0"};
  return DescriptorSpread{std::move(median.value()), std::move(scale.value())};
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
    auto spread =
        spread_at(j["organs"], name, descriptor_names(organ), origin + ": organs." + name);
    if (!spread.ok()) return spread.error();
    stats.organs[static_cast<int>(organ)] = std::move(spread.value());
  }
  if (!j.contains("image_faces") || !j["image_faces"].is_number_integer() ||
      j["image_faces"].get<long long>() < 1 || j["image_faces"].get<long long>() > stats.faces)
    return Error{origin + ": image_faces: expected a count of faces, at most faces"};
  stats.image_faces = j["image_faces"].get<int>();
  if (!j.contains("image") || !j["image"].is_object()) return Error{origin + ": image: missing"};
  for (ImageClass c : kImageClasses) {
    const std::string name(image_class_name(c));
    auto spread = spread_at(j["image"], name, image_feature_names(c), origin + ": image." + name);
    if (!spread.ok()) return spread.error();
    stats.image[static_cast<int>(c)] = std::move(spread.value());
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
  j["image_faces"] = stats.image_faces;
  for (ImageClass c : kImageClasses) {
    const DescriptorSpread& s = stats.of(c);
    nlohmann::ordered_json o;
    o["names"] =
        std::vector<std::string>(image_feature_names(c).begin(), image_feature_names(c).end());
    o["median"] = round6(s.median);
    o["scale"] = round6(s.scale);
    j["image"][std::string(image_class_name(c))] = o;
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
