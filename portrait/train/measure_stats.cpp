#include "portrait/train/measure_stats.hpp"

#include <algorithm>
#include <cmath>

namespace toonface::portrait {
namespace {

double median_of(std::vector<double> v) {
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  if (v.size() % 2 == 1) return v[mid];
  const double upper = v[mid];
  return (*std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid)) + upper) / 2;
}

}  // namespace

Result<FaceStats> measure_face_stats(const std::vector<FacePoints>& faces,
                                     std::vector<std::string> sources) {
  // Per organ, per descriptor: the values of the faces every organ measures.
  std::array<std::vector<std::vector<double>>, kOrganCount> values;
  int used = 0;
  for (const FacePoints& face : faces) {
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
  }
  constexpr int kMinFaces = 30;
  if (used < kMinFaces)
    return Error{"portrait stats: " + std::to_string(used) + " of " + std::to_string(faces.size()) +
                 " faces are frontal and measurable; at least " + std::to_string(kMinFaces) +
                 " are needed"};
  FaceStats stats;
  stats.faces = used;
  stats.sources = std::move(sources);
  for (Organ organ : kOrgans) {
    DescriptorSpread& spread = stats.organs[static_cast<int>(organ)];
    for (const std::vector<double>& column : values[static_cast<int>(organ)]) {
      const double m = median_of(column);
      std::vector<double> deviation;
      for (double v : column) deviation.push_back(std::abs(v - m));
      // 1.4826 MAD: the standard deviation of a normal spread; the floor
      // keeps a descriptor that hardly varies from dividing by ~0.
      spread.median.push_back(m);
      spread.scale.push_back(std::max(1.4826 * median_of(deviation), 1e-6));
    }
  }
  return stats;
}

}  // namespace toonface::portrait
