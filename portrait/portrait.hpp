// A personalized portrait from one face: its organs matched, its colours
// sampled, composed into a rig (the paper's cartoon generator, section
// III.A). What `toonface portrait` and the daemon's rig = "portrait" build.
#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "portrait/colours.hpp"
#include "portrait/compose.hpp"
#include "portrait/face_stats.hpp"
#include "portrait/match.hpp"
#include "portrait/organ_library.hpp"

namespace toonface::portrait {

// Why these landmarks make no portrait: "the face is turned ..." or "the
// eyes are closed ..."; nullopt when they do. (A portrait needs a frontal
// face with its eyes open: the drawings are of one.)
std::optional<std::string> why_not_portrait(const FacePoints& face);

// How good a frame is for the portrait, higher is better (frontal, eyes
// open, mouth closed); for picking frames out of a clip.
double portrait_frame_score(const FacePoints& face);

// The mean shape of several faces, each in its own face frame (so their
// sizes, places and rolls do not matter). Requires a non-empty list of
// measurable faces.
FacePoints mean_face(const std::vector<FacePoints>& faces);

struct Portrait {
  std::vector<OrganChoice> choices;  // per library class
  FaceColours sampled;               // what the photo showed
  Colours colours;                   // the palette colours set (sampled, then the hand's)
  nlohmann::ordered_json rig;        // the rig document
};

// Requires overrides and colours checked against the library
// (check_overrides, check_colours). `shape` gives the organs; `colour_face`
// are the landmarks in `bgr`'s pixels, where the colours are sampled (the
// same face; a clip's best frame). Any thread.
Portrait make_portrait(const OrganLibrary& library, const FaceStats& stats, const FacePoints& shape,
                       const cv::Mat& bgr, const FacePoints& colour_face,
                       const OrganOverrides& overrides, const Colours& colours,
                       const std::string& name);

// Every descriptor, every variant's distance and every colour, as JSON.
nlohmann::ordered_json portrait_report(const OrganLibrary& library, const Portrait& portrait);

}  // namespace toonface::portrait
