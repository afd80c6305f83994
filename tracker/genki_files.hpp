// Reading the GENKI-4K folder, shared by the pose and smile trainers.
#pragma once

#include <set>
#include <string>

#include "common/result.hpp"

namespace toonface::tracker {

// The file names (file0019.jpg) listed in carryover_duplicates.txt: crops that
// repeat the previous picture and must stay out of training and testing.
// '#' lines are comments.
Result<std::set<std::string>> read_genki_carryovers(const std::string& path);

// A file's bytes ("" when it cannot be read); duplicates are found by
// comparing them.
std::string read_file_bytes(const std::string& path);

}  // namespace toonface::tracker
