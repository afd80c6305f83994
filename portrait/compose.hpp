// Composing a portrait: the base parts and the chosen variant of every class,
// with the palette's colours filled in, as one rig document
// (docs/rig-format.md) that render, replay and run load like any rig.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "portrait/match.hpp"
#include "portrait/organ_library.hpp"

namespace toonface::portrait {

// Palette key -> "#rrggbb": the sampled or chosen colours, over the
// library's defaults.
using Colours = std::map<std::string, std::string>;

// Requires one choice per library class naming one of its variants
// (match_organs() gives that) and colours keyed by palette names with
// "#rrggbb" values (check_colours()). Parts are ordered by the library's
// layers (ties keep the library's order). Any thread.
nlohmann::ordered_json compose_rig(const OrganLibrary& library,
                                   const std::vector<OrganChoice>& choices, const Colours& colours,
                                   const std::string& name);

// Whether every key is a palette key and every value "#rrggbb".
Status check_colours(const OrganLibrary& library, const Colours& colours);

}  // namespace toonface::portrait
