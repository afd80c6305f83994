// Fits the geometric pose mapping (geometric_pose.hpp) on GENKI-4K's
// pose-labelled face crops and writes it as a pose model file.
#pragma once

#include <string>

#include "common/result.hpp"
#include "tracker/pose_model.hpp"

namespace toonface::tracker {

struct PoseTrainingOptions {
  // Duplicate groups (identical files) of which the smallest file number
  // is a multiple of this are held out for testing; the rest train.
  int held_out_every = 5;
  // The 64x64 crops are enlarged to this side before the landmarks are fitted
  // (dlib's detector needs ~80 px faces; the predictor's points are whole pixels).
  int work_size_px = 256;
  // true: dlib's detector frames the face, falling back to the crop mapped
  // to a detector-like box when it finds none; false: always the mapped crop
  // (find_faces' assume_face). Both gave the same held-out errors (within
  // 0.05 deg) and the mapped crop is 10x faster, hence the default.
  bool detect_in_crops = false;
  std::string shape_model_path = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
};

// genki_dir holds file0001.jpg.., labels.txt (`smile yaw pitch roll`,
// radians, line i = file i) and carryover_duplicates.txt (files dropped).
// Prints progress, GENKI's sign convention as found from the data, and the
// held-out mean absolute errors to stderr. Blocks for about a minute.
// Guarantees: on success `out_path` holds the model and the returned info
// is what was written to it. Errors name the file or folder at fault.
Result<PoseFitInfo> train_pose_model(const std::string& genki_dir, const std::string& out_path,
                                     const PoseTrainingOptions& options = {});

}  // namespace toonface::tracker
