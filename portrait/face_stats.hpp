// How real faces' organ descriptors are spread: the normalisation of the
// organ-match model (models/portrait/face_stats.json, made by `toonface
// portrait-stats`, see models/README.md).
//
// A face's descriptor d becomes z = (d - median) / scale, scale being the
// spread of real faces (1.4826 x the median absolute deviation: the standard
// deviation for a normal spread, not thrown by a few badly fitted faces). A
// z of 1 is then equally unusual for every descriptor, so no one descriptor
// decides the match by its unit alone.
//
// The image features (portrait/image_features.hpp) are spread differently:
// most real faces have no beard and no glasses, so their median absolute
// deviation is about 0. Their scale is the standard deviation instead,
// which the faces that do have one widen.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.hpp"
#include "portrait/descriptors.hpp"
#include "portrait/image_features.hpp"

namespace toonface::portrait {

inline constexpr std::string_view kFaceStatsFormat = "toonface-portrait-stats";
inline constexpr int kFaceStatsVersion = 2;  // 2: the image features

struct DescriptorSpread {
  std::vector<double> median;  // per descriptor_names(organ)
  std::vector<double> scale;   // > 0
};

struct FaceStats {
  std::array<DescriptorSpread, kOrganCount> organs;
  std::array<DescriptorSpread, kImageClassCount> image;  // per image class
  int faces = 0;                                         // how many faces it was measured on
  int image_faces = 0;                                   // ... of which had a colour photo measured
  std::vector<std::string> sources;                      // where they came from (free text)

  const DescriptorSpread& of(Organ organ) const { return organs[static_cast<int>(organ)]; }
  const DescriptorSpread& of(ImageClass c) const { return image[static_cast<int>(c)]; }
};

// Loads and checks the file: its format and version, every organ with the
// right number of finite values, scales > 0. Errors are one line naming the
// file. Any thread.
Result<FaceStats> load_face_stats(const std::string& path);
Result<FaceStats> parse_face_stats(std::string_view json_text, const std::string& origin);

// The file's text (what load_face_stats reads back), deterministic.
std::string face_stats_json(const FaceStats& stats);

// z-scores of one organ's descriptors. Requires values.size() to match.
std::vector<double> normalised(const DescriptorSpread& spread, const std::vector<double>& values);

}  // namespace toonface::portrait
