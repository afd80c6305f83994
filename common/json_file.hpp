// Parsing the JSON files toonface reads (rigs, model files), with bounds on
// nesting and on numbers.
//
// Why: nlohmann's parser itself is iterative, but copying, comparing,
// merging and printing a value recurse once per level, so a 100000-deep
// array in a model file overflowed the stack; and get<int>() or get<float>()
// of 1e300 is undefined behaviour. No file of ours nests deeper than 8
// levels (a rig) or holds a number beyond +-6000 (a pose model's).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "common/file_read.hpp"
#include "common/result.hpp"

namespace toonface {

inline constexpr int kMaxJsonDepth = 64;
inline constexpr double kMaxJsonMagnitude = 1e9;

// The document in `text`. Errors name `origin` and the problem:
//   "kid.json: not valid JSON ([json.exception.parse_error.101] ...)"
//   "kid.json: JSON nested deeper than 64 levels"
//   "kid.json: number 1e+300 is beyond +-1e9"
// Any thread; never throws.
Result<nlohmann::json> parse_json(std::string_view text, const std::string& origin,
                                  int max_depth = kMaxJsonDepth);

// read_regular_file (common/file_read.hpp) then parse_json: a regular file
// of at most max_bytes. `what` names the kind of file ("rig file").
Result<nlohmann::json> read_json_file(const std::string& path, std::uintmax_t max_bytes,
                                      std::string_view what);

// Whether `j` is an object whose "format" is `format` and "version" is
// `version`. Errors: "ORIGIN: not a FORMAT file", "ORIGIN: version 2, this
// toonface reads version 1" (or "version missing").
Status check_format(const nlohmann::json& j, const std::string& origin, std::string_view format,
                    int version);

}  // namespace toonface
