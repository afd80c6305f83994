// Measuring the organ-match model's normalisation (portrait/face_stats.hpp)
// on real faces: `toonface portrait-stats`. Tooling, not linked into the
// daemon's runtime path.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "portrait/face_stats.hpp"

namespace toonface::portrait {

// The spread of the faces' descriptors. Faces some organ cannot be measured
// on, or turned too far to say (kMaxFrontalTurn), are left out. `features`
// is empty or one per face (nullopt: no colour photo of it); the image
// features' spread is taken over the kept faces that have them, each
// feature over the faces it was known on. Requires at least 30 faces left,
// and 30 with image features (else an error says how many there were). Any
// thread.
Result<FaceStats> measure_face_stats(const std::vector<FacePoints>& faces,
                                     const std::vector<std::optional<ImageFeatures>>& features,
                                     std::vector<std::string> sources);

}  // namespace toonface::portrait
