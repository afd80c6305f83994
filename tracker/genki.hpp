// GENKI-4K's pose-labelled crops with fitted landmarks, for fitting and
// scoring head-pose estimators (the PnP depth scale, `toonface eval`).
#pragma once

#include <string>
#include <vector>

#include "common/result.hpp"
#include "tracker/face.hpp"
#include "tracker/face_tracker.hpp"

namespace toonface::tracker {

struct GenkiFace {
  int file_number = 0;  // fileNNNN.jpg
  Landmarks landmarks;  // in the enlarged crop (work_size_px square)
  HeadPose label;       // GENKI's label in the project's convention (docs/pose.md)
  bool held_out = false;
};

// Reads labels.txt and carryover_duplicates.txt, drops the carry-overs,
// keeps each group of identical files on the side of its first member
// (held out when that number is a multiple of held_out_every, the split of
// `train pose`), enlarges each crop to work_size_px and fits the landmarks in
// the crop-mapped box (find_faces(kGenkiCrop)). Blocks for ~10 s.
// Errors name the file or folder.
Result<std::vector<GenkiFace>> load_genki_faces(const std::string& genki_dir, FaceTracker& tracker,
                                                int work_size_px = 256, int held_out_every = 5);

}  // namespace toonface::tracker
