// The organ-match model: the face's descriptors against every variant's
// (docs/portrait.md, "Matching").
//
// The paper trained its organ-match model on 400 hand-labelled faces; there
// are no labels here, so the model is fitted on the spread of real faces
// instead. A face's descriptors are z-scored against real faces
// (portrait/face_stats.hpp) and each variant's against the variants of its
// class: a drawing depicts "wider than most", not a literal width (cartoon
// eyes are three times a real eye's size). The choice is the variant
// nearest in that space, and every distance is kept for the report.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "portrait/descriptors.hpp"
#include "portrait/face_stats.hpp"
#include "portrait/organ_library.hpp"

namespace toonface::portrait {

struct OrganChoice {
  std::string organ_class;
  std::string variant;
  bool by_hand = false;         // an override named it
  bool from_landmarks = false;  // chosen by the match on the landmarks
  bool from_image = false;      // chosen by the match on the image features
  std::vector<double> values;   // the face's descriptors or image features (NaN: unknown)
  std::vector<double> z;        // ... normalised by real faces
  // Per variant in library order: its distance in z space (empty when the
  // class was not matched).
  std::vector<std::pair<std::string, double>> distances;
};

// Per class: "auto" (or absent) to match, or a variant's name.
using OrganOverrides = std::map<std::string, std::string>;

// One choice per library class, in library order. Requires `overrides` to
// name only classes and variants of the library (check_overrides()). The
// image classes (hair, beard, glasses) are matched on `features` when given
// (nullptr: no colour photo to measure), in the units they are measured in
// (a variant's are measured on its drawing, so they mean the same thing),
// each over the real faces' scale; a feature the photo did not show is left
// out. Without features, or with none known, a class takes its override or
// its first variant, the library's default. Any thread.
std::vector<OrganChoice> match_organs(const OrganLibrary& library, const FaceStats& stats,
                                      const FacePoints& face, const ImageFeatures* features,
                                      const OrganOverrides& overrides);

// Whether every override names a class and one of its variants (or "auto");
// the error lists the variants of the class it got wrong.
Status check_overrides(const OrganLibrary& library, const OrganOverrides& overrides);

}  // namespace toonface::portrait
