// Tight face crops made from annotated photos, to measure how stills framed
// unlike GENKI-4K's crops are fitted (StillFraming::kCropIsTheFace, issue 14).
// Evaluation only: nothing at run time uses it.
#pragma once

#include <opencv2/core/mat.hpp>

#include "tracker/face.hpp"

namespace toonface::tracker {

struct TightCrop {
  cv::Mat gray;     // side_px x side_px
  Landmarks truth;  // the annotation in the crop's pixels
};

// The square of side margin x the larger side of the annotation's bounds,
// centred on them (margin 1: the outermost points touch the crop's edges),
// shrunk to `small_px` (as the 64 px crops of face data sets are) and
// enlarged to `side_px` as the stills' trainers enlarge GENKI's crops.
// Parts outside the photo repeat its border. Requires gray CV_8UC1,
// margin > 0, 0 < small_px <= side_px.
TightCrop make_tight_crop(const cv::Mat& gray, const Landmarks& truth, double margin,
                          int small_px = 64, int side_px = 256);

}  // namespace toonface::tracker
