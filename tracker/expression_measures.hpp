// First-cut geometric expression measures (the SVM smile regressor of the
// seed paper is a later issue). Pure functions of the 68 iBUG points.
#pragma once

#include "tracker/face.hpp"

namespace toonface::tracker {

// Eye aspect ratio of one eye's six points p0..p5 (iBUG 36-41 or 42-47):
// (|p1-p5| + |p2-p4|) / (2 |p0-p3|). About 0.3 open, below 0.15 closed.
// first_index: 36 (image-left eye) or 42 (image-right eye). Returns 0 for a
// degenerate eye (corners on top of each other).
double eye_aspect_ratio(const Landmarks& landmarks, int first_index);

// EAR 0.10 -> 0, 0.30 -> 1, linear, clamped to [0, 1].
double eye_openness_from_ear(double ear);

// Inner-lip gap (points 62-66) over the eye-centre distance, before mapping.
double mouth_gap_ratio(const Landmarks& landmarks);

// Guarantees: smile in [0, 100], the other measures in [0, 1]; a degenerate
// shape (eyes on top of each other) gives the neutral Expression{}.
Expression measure_expression(const Landmarks& landmarks);

}  // namespace toonface::tracker
