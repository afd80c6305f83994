// `toonface portrait`, `toonface train portrait-stats`: the personalized
// portrait (portrait/, docs/portrait.md).
#pragma once

#include <string>
#include <vector>

namespace toonface::daemon {

struct PortraitArgs {
  std::string input;        // a photo, or a clip (several frontal frames averaged)
  std::string out_path;     // the rig file to write
  std::string sheet_path;   // optional: the photo beside the portrait's contact sheet
  std::string report_path;  // optional: descriptors, distances, colours (JSON)
  // CLASS=VARIANT (or auto) and KEY_colour=#rrggbb: the hand's choices.
  std::vector<std::string> sets;
  bool list = false;        // print the library's classes and variants instead
  std::string config_path;  // optional: its [tracker] (and [log]) settings
};
// Exit 0; 1 when the input has no usable face (none, turned away, eyes
// closed) or a file cannot be read or written (nothing is left half
// written); 2 for a bad --set.
int run_portrait(const PortraitArgs& args);

struct EvalPortraitArgs {
  std::string data_dir;     // the shared data (default: as eval's)
  std::string config_path;  // optional: its [tracker] settings
};
// Prints issue 16's measures 1 (same person, same portrait, on the one-person
// clips) and 5 (the cost of one portrait from a photo).
int run_eval_portrait(const EvalPortraitArgs& args);

struct TrainPortraitStatsArgs {
  std::vector<std::string> data_dirs;  // folders of iBUG .pts files
  std::string out_path;
};
// Measures the organ-match model's normalisation on the annotated faces.
int run_train_portrait_stats(const TrainPortraitStatsArgs& args);

}  // namespace toonface::daemon
