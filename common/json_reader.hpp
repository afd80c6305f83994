// Reading a validated JSON document (a rig, a VDFES template): every check
// fails with the one line the loader returns. The readers unwind with
// JsonProblem to their entry point, which catches it (run_reading()) and
// returns it as an Error: no exception leaves the loader.
//
// Why: nlohmann's const operator[] of a missing key is undefined behaviour
// (an assertion in debug builds), so no reader uses it; and each loader
// checked keys, fields and numbers the same way.
#pragma once

#include <algorithm>
#include <cmath>
#include <exception>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "common/result.hpp"

namespace toonface::json_reader {

struct JsonProblem {
  std::string message;
};

[[noreturn]] inline void fail(const std::string& message) {
  throw JsonProblem{message};
}

inline void check_keys(const nlohmann::json& object,
                       std::initializer_list<std::string_view> allowed, const std::string& where) {
  if (!object.is_object()) fail(where + ": expected an object");
  for (const auto& [key, value] : object.items())
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
      fail(where + ": unknown key '" + key + "'");
}

// The value at `key` of an object.
inline const nlohmann::json& field(const nlohmann::json& object, const char* key,
                                   const std::string& where) {
  if (!object.is_object()) fail(where + ": expected an object");
  const auto it = object.find(key);
  if (it == object.end()) fail(where + ": missing '" + std::string(key) + "'");
  return *it;
}

inline double number(const nlohmann::json& j, const std::string& where) {
  if (!j.is_number()) fail(where + ": expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(where + ": not a finite number");
  return v;
}

// `read()`'s value, or the problem it failed with as an Error (any other
// exception as "ORIGIN: what").
template <typename Read>
auto run_reading(const std::string& origin, Read&& read) -> Result<decltype(read())> {
  try {
    return read();
  } catch (const JsonProblem& p) {
    return Error{p.message};
  } catch (const std::exception& e) {
    return Error{origin + ": " + e.what()};
  }
}

}  // namespace toonface::json_reader
