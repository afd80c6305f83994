// Measuring the organ-match model's normalisation (portrait/face_stats.hpp)
// on real faces: `toonface portrait-stats`. Tooling, not linked into the
// daemon's runtime path.
#pragma once

#include <string>
#include <vector>

#include "common/result.hpp"
#include "portrait/face_stats.hpp"

namespace toonface::portrait {

// The spread of the faces' descriptors. Faces some organ cannot be measured
// on, or turned too far to say (frontal_enough()), are left out. Requires at
// least 30 faces left (else an error says how many there were). Any thread.
Result<FaceStats> measure_face_stats(const std::vector<FacePoints>& faces,
                                     std::vector<std::string> sources);

}  // namespace toonface::portrait
