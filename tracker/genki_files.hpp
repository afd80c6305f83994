// Reading the GENKI-4K folder, shared by the pose and smile trainers.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "common/result.hpp"

namespace toonface::tracker {

// The file names (file0019.jpg) listed in carryover_duplicates.txt: crops that
// repeat the previous picture and must stay out of training and testing.
// '#' lines are comments.
Result<std::set<std::string>> read_genki_carryovers(const std::string& path);

// One line of labels.txt (line i = fileNNNN.jpg with NNNN = i): the smile
// flag and GENKI's head pose in radians, in GENKI's own signs (docs/pose.md).
struct GenkiLabel {
  int smile = 0;  // 0 or 1
  double yaw_rad = 0, pitch_rad = 0, roll_rad = 0;
};
// Blank lines are skipped; a line that is not `smile yaw pitch roll` with a
// 0/1 smile is an error naming the file and the line.
Result<std::vector<GenkiLabel>> read_genki_labels(const std::string& path);

// A file's bytes ("" when it cannot be read); duplicates are found by
// comparing them.
std::string read_file_bytes(const std::string& path);

}  // namespace toonface::tracker
