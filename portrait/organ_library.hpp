// The cartoon organ library (the paper's "cartoon material database"):
// drawings of each organ class as rig parts, loaded from
// models/portrait/organs.json (written by models/portrait/author_organs.py;
// format: docs/portrait.md).
//
// A variant of a landmark-described class (face, eyes, brows, nose, mouth)
// declares the landmark points its drawing depicts, in head units; its
// descriptor is measured from them here, by the same functions as a face's
// (portrait/descriptors.hpp), never typed in.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.hpp"
#include "portrait/descriptors.hpp"
#include "portrait/face_stats.hpp"
#include "portrait/image_features.hpp"

namespace toonface::portrait {

inline constexpr std::string_view kOrganLibraryFormat = "toonface-organs";
inline constexpr int kOrganLibraryVersion = 1;

// Every class, in the order the library lists and reports them. The last
// three are told from the image, not the landmarks.
inline constexpr std::array<std::string_view, 8> kOrganClasses = {
    "face", "eyes", "brows", "nose", "mouth", "hair", "beard", "glasses"};

struct Variant {
  std::string name;   // lower_case, unique in its class
  std::string label;  // for people: "Long, wavy"
  // What the drawing depicts: landmark classes per descriptor_names(),
  // measured on the points it declares; image classes per
  // image_feature_names(), measured on its drawing (drawn over the default
  // face, portrait/drawing.hpp), less the class's reference (below).
  std::vector<double> descriptor;
  nlohmann::json parts;  // rig parts (docs/rig-format.md); colours may be "$palette_key"
};

struct OrganClass {
  std::string name;                 // one of kOrganClasses
  std::optional<Organ> organ;       // set for the landmark-described classes
  std::optional<ImageClass> image;  // set for hair, beard, glasses
  std::vector<Variant> variants;
  // Image classes whose default is "none" (beard, glasses): a variant's
  // features are taken relative to the drawing of "none", as a face's are to
  // the median real face (which has neither): the drawings leave out what a
  // real face has there anyway (the philtrum's shadow, the eyelids' edges).
  // Hair is measured as it is.
  bool relative = false;
  // How the variants' descriptors spread (mean and standard deviation over
  // the class): the cartoon side of the match (portrait/match.hpp).
  DescriptorSpread spread;

  const Variant* find(std::string_view variant) const;
};

struct OrganLibrary {
  nlohmann::json head;        // the rig's "head" object
  nlohmann::json parameters;  // the rig's "parameters" object
  nlohmann::json base_parts;  // parts every portrait has (neck, ears, cheeks, ...)
  // Layer names in draw order for parts of equal depth (composition order).
  std::vector<std::string> layers;
  // Default colours by key ("skin", "hair", ...), "#rrggbb".
  std::map<std::string, std::string> palette;
  std::vector<OrganClass> classes;  // in kOrganClasses order

  const OrganClass& of(std::string_view organ_class) const;  // requires a kOrganClasses name
};

// Loads and checks the library: format and version; every class present
// with at least two variants; names unique; every landmark variant declares
// exactly its organ's points and they measure; every "$key" colour is in
// the palette; every part has a layer from `layers`. Errors are one line,
// "FILE: classes.eyes[3] 'narrow': problem". (The parts themselves are
// checked as a rig when a portrait is composed and loaded.) The image
// classes' variants are drawn and measured here. Any thread.
Result<OrganLibrary> load_organ_library(const std::string& path);
Result<OrganLibrary> parse_organ_library(std::string_view json_text, const std::string& origin);

}  // namespace toonface::portrait
