// Feature vectors of the smile and emotion classifiers. One implementation
// serves training (GENKI-4K, CK+) and the live tracker, so the two cannot
// drift apart. Features are pose- and scale-normalized: landmarks are
// expressed in a face frame fixed by the eye centres, and appearance is
// sampled in that frame.
#pragma once

#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "tracker/face.hpp"

namespace toonface::tracker {

// The eye centres (means of iBUG 36-41 and 42-47) sit at (-0.5, 0) and
// (0.5, 0); v grows toward the mouth. Removes translation, roll and scale.
struct FaceFrame {
  bool valid = false;     // false: eyes on top of each other
  cv::Point2f origin_px;  // midpoint of the eye centres
  cv::Point2f u_axis_px;  // image vector of one face unit along the eye line
  cv::Point2f v_axis_px;  // image vector of one face unit toward the mouth
};
FaceFrame face_frame(const Landmarks& landmarks);
// Requires frame.valid.
cv::Point2f to_face_units(const FaceFrame& frame, cv::Point2f point_px);

// A named run of consecutive features; a model file stores its layout and is
// refused when it differs from the code's.
struct FeatureBlock {
  std::string name;
  int count = 0;
};
int feature_count(const std::vector<FeatureBlock>& layout);

// Smile: mouth, nose-base and lower-jaw (cheek) points in face units, and a
// HOG descriptor of the mouth region sampled at 32 px per face unit.
std::vector<FeatureBlock> smile_feature_layout();
// Emotion: all 68 points in face units and a HOG descriptor of the face
// from the brows to below the mouth.
std::vector<FeatureBlock> emotion_feature_layout();

// `gray`: CV_8UC1, the image the landmarks are in (any resolution).
// Returns feature_count(layout) values, or an empty vector for a degenerate
// shape. Cost: about 0.05 ms (smile) and 0.1 ms (emotion).
std::vector<float> smile_features(const cv::Mat& gray, const Landmarks& landmarks);
std::vector<float> emotion_features(const cv::Mat& gray, const Landmarks& landmarks);

// The frame-aligned patch behind the HOG blocks, for inspection: a
// `size_px` image whose top-left corner is at face units `top_left` and
// that samples `px_per_unit` pixels per face unit. Downscaling goes through
// an area filter so webcam frames and small crops see the same patch.
cv::Mat aligned_patch(const cv::Mat& gray, const FaceFrame& frame, cv::Point2f top_left,
                      cv::Size size_px, float px_per_unit);

}  // namespace toonface::tracker
