// `toonface vdfes ...`: the premium rig's builder tools (docs/vdfes.md).
#pragma once

#include <string>

namespace toonface::daemon {

struct VdfesSketchesArgs {
  std::string folder;  // a character: template.json and its sets' SVGs
};
// Reads and checks a character's template and sketches, and prints what
// each set draws per view (strokes and their points). Exit 0; 1 with one
// line naming the file, layer, stroke and problem.
int run_vdfes_sketches(const VdfesSketchesArgs& args);

struct VdfesCheckArgs {
  std::string folder;
};
// Builds what is built so far of the character's base model and prints
// the fidelity measures as JSON (docs/vdfes.md, "Measures"): per closed
// component and drawn view (the mirrored ones too), the silhouette IoU of
// the rough (inflated) and of the fitted mesh. Exit 0; 1 with one line when
// the sketches do not read.
int run_vdfes_check(const VdfesCheckArgs& args);

}  // namespace toonface::daemon
