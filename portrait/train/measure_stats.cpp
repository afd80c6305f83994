#include "portrait/train/measure_stats.hpp"

#include <algorithm>
#include <cmath>

#include "common/check.hpp"
#include "common/stats.hpp"

namespace toonface::portrait {

Result<FaceStats> measure_face_stats(const std::vector<FacePoints>& faces,
                                     const std::vector<std::optional<ImageFeatures>>& features,
                                     std::vector<std::string> sources) {
  TOONFACE_CHECK(features.empty() || features.size() == faces.size(),
                 "measure_face_stats(): one image feature set per face, or none");
  // Per organ, per descriptor: the values of the faces every organ measures.
  std::array<std::vector<std::vector<double>>, kOrganCount> values;
  std::array<std::vector<std::vector<double>>, kImageClassCount> image_values;
  int used = 0, image_used = 0;
  for (std::size_t n = 0; n < faces.size(); ++n) {
    const FacePoints& face = faces[n];
    const std::optional<double> turn = turn_measure(face);
    if (!turn || *turn > kMaxFrontalTurn) continue;
    std::array<std::vector<double>, kOrganCount> described;
    bool all = true;
    for (Organ organ : kOrgans) {
      auto d = describe(organ, face);
      if (!d) {
        all = false;
        break;
      }
      described[static_cast<int>(organ)] = std::move(*d);
    }
    if (!all) continue;
    ++used;
    for (Organ organ : kOrgans) {
      auto& columns = values[static_cast<int>(organ)];
      const auto& d = described[static_cast<int>(organ)];
      columns.resize(d.size());
      for (std::size_t i = 0; i < d.size(); ++i) columns[i].push_back(d[i]);
    }
    if (features.empty() || !features[n]) continue;
    ++image_used;
    for (ImageClass c : kImageClasses) {
      auto& columns = image_values[static_cast<int>(c)];
      const auto& d = features[n]->of(c);
      columns.resize(d.size());
      for (std::size_t i = 0; i < d.size(); ++i)
        if (std::isfinite(d[i])) columns[i].push_back(d[i]);
    }
  }
  constexpr int kMinFaces = 30;
  if (used < kMinFaces)
    return Error{"portrait stats: " + std::to_string(used) + " of " + std::to_string(faces.size()) +
                 " faces are frontal and measurable; at least " + std::to_string(kMinFaces) +
                 " are needed"};
  if (image_used < kMinFaces)
    return Error{"portrait stats: " + std::to_string(image_used) +
                 " frontal faces have a colour photo measured; at least " +
                 std::to_string(kMinFaces) + " are needed"};
  FaceStats stats;
  stats.faces = used;
  stats.image_faces = image_used;
  stats.sources = std::move(sources);
  for (Organ organ : kOrgans) {
    DescriptorSpread& spread = stats.organs[static_cast<int>(organ)];
    for (const std::vector<double>& column : values[static_cast<int>(organ)]) {
      const double m = median(column);
      std::vector<double> deviation;
      for (double v : column) deviation.push_back(std::abs(v - m));
      // 1.4826 MAD: the standard deviation of a normal spread; the floor
      // keeps a descriptor that hardly varies from dividing by ~0.
      spread.median.push_back(m);
      spread.scale.push_back(std::max(1.4826 * median(deviation), 1e-6));
    }
  }
  for (ImageClass c : kImageClasses) {
    DescriptorSpread& spread = stats.image[static_cast<int>(c)];
    for (const std::vector<double>& column : image_values[static_cast<int>(c)]) {
      if (column.empty()) return Error{"portrait stats: an image feature was never measured"};
      double mean = 0, var = 0;
      for (double v : column) mean += v / static_cast<double>(column.size());
      for (double v : column) var += (v - mean) * (v - mean) / static_cast<double>(column.size());
      spread.median.push_back(median(column));
      // The standard deviation (face_stats.hpp); the floor as above.
      spread.scale.push_back(std::max(std::sqrt(var), 0.02));
    }
  }
  return stats;
}

}  // namespace toonface::portrait
