// Where and how finely the video tracker's detector looks for a face.
//
// dlib's HOG detector sees faces of 80 px and up in the image it scans, so a
// face of f px needs the frame scaled by 80/f. What matters is the smallest
// face wanted, in pixels, whatever the frame size (`min_face_px`). Scanning a
// 1920x1080 frame at 2x for 40 px faces costs about 16 times a scan at half
// size, so the search goes coarse to fine: a cheap scan of a small copy
// first (big faces), then one octave of face sizes finer at each pass, each
// pass scanning only the pyramid levels the coarser ones could not see, and
// it stops at the first pass that finds a face. Passes on big images are
// split into two bands scanned on two threads.
#pragma once

#include <opencv2/core/mat.hpp>
#include <span>
#include <vector>

#include "tracker/detector.hpp"

namespace toonface::tracker {

// One scan: the frame resized by `scale`, then dlib's pyramid on it cut to
// `max_levels` levels (0: all).
struct ScanPass {
  double scale = 1;
  int max_levels = 0;
  bool operator==(const ScanPass&) const = default;
};

// The coarsest pass scans at most this wide (a VGA frame at half size, the
// old default, stays what it was).
inline constexpr int kCoarsestScanWidthPx = 480;
// Levels that cover one octave of face sizes (dlib's pyramid steps by 6/5).
inline constexpr int kLevelsPerOctave = 4;

// Requires frame.width > 0, min_face_px > 0.
// Guarantees: passes coarse to fine; the first scans every level, the others
// kLevelsPerOctave; the last one's scale is FaceDetector::kSmallestFacePx /
// min_face_px, so together they see faces from min_face_px to the frame's
// size.
std::vector<ScanPass> search_passes(cv::Size frame, double min_face_px);

// The leading passes that together see faces of `face_px` and larger (all of
// them when face_px is below what the last one sees): what the tracker's
// once-a-second check of a followed face needs.
std::span<const ScanPass> passes_seeing(std::span<const ScanPass> passes, double face_px);

// The smallest face, in frame pixels, that `pass` sees.
double smallest_face_px(const ScanPass& pass);

// Runs passes on one frame. Not thread-safe: one thread (the acquisition
// worker) owns it; it runs a second thread of its own inside run() only.
class FaceSearch {
 public:
  struct Result {
    std::vector<FaceDetector::Scored> found_px;  // frame pixels, largest first
    int passes_run = 0;
  };
  // Requires gray CV_8UC1. stop_at_first_face: stop after the first pass
  // that finds a face (score >= 0). Weaker candidates (adjust_threshold <= score
  // < 0) are reported too.
  Result run(const cv::Mat& gray, std::span<const ScanPass> passes, bool stop_at_first_face,
             double adjust_threshold);

 private:
  std::vector<FaceDetector::Scored> scan(const cv::Mat& scaled, const ScanPass& pass,
                                         double adjust_threshold);

  FaceDetector detector_;         // the calling thread's
  FaceDetector second_detector_;  // the second band's thread's
};

}  // namespace toonface::tracker
