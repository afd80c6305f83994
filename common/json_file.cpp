#include "common/json_file.hpp"

#include <cmath>

namespace toonface {

Result<nlohmann::json> parse_json(std::string_view text, const std::string& origin, int max_depth) {
  using Json = nlohmann::json;
  std::string problem;
  // The callback sees each container open at its depth and each value as it
  // is read; a container too deep is discarded (never built), and after the
  // first problem everything is, so the whole document is refused below.
  const Json::parser_callback_t check = [&](int depth, Json::parse_event_t event, Json& parsed) {
    if (!problem.empty()) return false;
    if ((event == Json::parse_event_t::object_start || event == Json::parse_event_t::array_start) &&
        depth >= max_depth) {
      problem = "JSON nested deeper than " + std::to_string(max_depth) + " levels";
      return false;
    }
    if (event == Json::parse_event_t::value && parsed.is_number() &&
        !(std::abs(parsed.get<double>()) <= kMaxJsonMagnitude)) {
      problem = "number " + parsed.dump() + " is beyond +-1e9";
      return false;
    }
    return true;
  };
  Json doc;
  try {
    doc = Json::parse(text.begin(), text.end(), check);
  } catch (const Json::exception& e) {
    if (!problem.empty()) return Error{origin + ": " + problem};
    return Error{origin + ": not valid JSON (" + e.what() + ")"};
  }
  if (!problem.empty()) return Error{origin + ": " + problem};
  return doc;
}

Result<nlohmann::json> read_json_file(const std::string& path, std::uintmax_t max_bytes,
                                      std::string_view what) {
  Result<std::string> text = read_regular_file(path, max_bytes, what);
  if (!text.ok()) return text.error();
  return parse_json(text.value(), path);
}

Status check_format(const nlohmann::json& j, const std::string& origin, std::string_view format,
                    int version) {
  if (!j.is_object() || !j.contains("format") || j["format"] != format)
    return Error{origin + ": not a " + std::string(format) + " file"};
  if (!j.contains("version") || !j["version"].is_number_integer() ||
      j["version"].get<long long>() != version)
    return Error{origin + ": version " + (j.contains("version") ? j["version"].dump() : "missing") +
                 ", this toonface reads version " + std::to_string(version)};
  return Status::success();
}

}  // namespace toonface
