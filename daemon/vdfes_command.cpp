#include "daemon/vdfes_command.hpp"

#include <cstdio>

#include "avatar/vdfes/build/sketch.hpp"
#include "daemon/commands.hpp"
#include "daemon/logging.hpp"

namespace toonface::daemon {

int run_vdfes_sketches(const VdfesSketchesArgs& args) {
  auto sketches = vdfes::read_sketches(args.folder);
  if (!sketches.ok()) {
    print_error(sketches.error().message);
    return kExitFailure;
  }
  const vdfes::CharacterTemplate& c = sketches->character;
  std::printf("%s: %zu components, %zu sets, grid %zu latitudes x %zu longitudes%s\n",
              c.name.c_str(), c.components.size(), c.sets.size(), c.latitudes_deg.size(),
              c.longitudes_deg.size(), c.symmetric ? " (symmetric: longitudes >= 0 drawn)" : "");
  for (const vdfes::SketchSet& set : sketches->sets) {
    std::printf("  set %s:\n", set.name.c_str());
    for (const vdfes::SketchView& v : set.views) {
      std::size_t points = 0;
      for (const vdfes::Stroke& s : v.strokes) points += s.points.size();
      std::printf("    %-16s %3zu strokes, %5zu points\n", v.layer.c_str(), v.strokes.size(),
                  points);
    }
  }
  return kExitOk;
}

}  // namespace toonface::daemon
