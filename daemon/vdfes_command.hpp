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

}  // namespace toonface::daemon
