// The tracker's video measures (issue 3), shared by `toonface eval` and the
// tests so both score the same thing.
#pragma once

#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "tracker/detector.hpp"
#include "tracker/face.hpp"

namespace toonface::tracker {

// Frames where a CLM-framework reference pose file (frame, ms, 1, Tx, Ty, Tz
// in mm, Rx, Ry, Rz in rad per line) says the head is still: rotation moves
// < 0.5 deg and translation < 3 mm between neighbours over +-2 frames.
// Guarantees size n (frames past the file's end are not still).
Result<std::vector<bool>> still_frames(const std::string& pose_path, size_t n);

// Mean absolute second difference of the 68 points divided by the outer-eye
// distance (points 36, 45), over the `still` frames whose neighbours are
// tracked too. 0 when there is none. Requires still.size() == shapes.size().
double still_face_jitter(const std::vector<std::optional<Landmarks>>& shapes,
                         const std::vector<bool>& still);

// The shift d in [-max_shift, max_shift] that maximises the Pearson
// correlation of raw[t] with smooth[t + d] (NaN entries skipped): how many
// frames `smooth` trails `raw`.
int trailing_frames(const std::vector<double>& raw, const std::vector<double>& smooth,
                    int max_shift = 5);

// Clips made from a grey clip to try small faces on any frame size (issue
// 14): the clip downscaled to 320x240 and to 213x160, and the clip at a
// quarter of its width and height in the middle of a black 1920x1080 frame
// (video14's 166 px faces become about 41 px there).
struct MadeClip {
  std::string name;
  std::vector<cv::Mat> gray;
};
// Requires every frame CV_8UC1 of one size.
std::vector<MadeClip> small_face_clips(const std::vector<cv::Mat>& gray);

// Whether plain dlib finds a face: its HOG detector on the whole frame
// upsampled once, as its own examples run it (the coverage baseline).
class PlainDlib {
 public:
  bool finds_face(const cv::Mat& gray) { return !detector_.detect(gray, 1).empty(); }

 private:
  FaceDetector detector_;
};

}  // namespace toonface::tracker
