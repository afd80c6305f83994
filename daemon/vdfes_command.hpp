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
// Builds the character's base model and key deformations and prints the
// fidelity measures as JSON (docs/vdfes.md, "Measures"): per closed
// component and drawn view (the mirrored ones too), the silhouette IoU of
// the rough (inflated) and of the fitted mesh; each feature curve against
// the character's 3D truth; each component's mesh; per key view each
// stroke's reproduction, folds and build time. Exit 0; 1 with one line when
// the sketches do not read.
int run_vdfes_check(const VdfesCheckArgs& args);

struct VdfesBuildArgs {
  std::string folder;
  std::string output;  // the model file; empty: FOLDER/../NAME.vdfes
};
// Builds the character's premium model (the base model, every key view,
// the action shapes) and writes it as a model file (avatar/vdfes/model.hpp):
// byte-identical for the same sources. Prints the build times. Exit 0; 1
// with one line when the sketches do not read or a component cannot be
// built, or the file cannot be written.
int run_vdfes_build(const VdfesBuildArgs& args);

}  // namespace toonface::daemon
