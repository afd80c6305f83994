#include "tracker/expression_features.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "common/check.hpp"

namespace toonface::tracker {
namespace {

cv::Point2f mean_of(const Landmarks& landmarks, int first, int count) {
  cv::Point2f sum(0, 0);
  for (int i = first; i < first + count; ++i) sum += landmarks.points_px[i];
  return sum / static_cast<float>(count);
}

// 32 px per face unit gives the mouth about 28 px of width: enough for HOG's
// 8 px cells to see the lip line and the corners.
constexpr float kPxPerUnit = 32;

// Mouth region: 1.5 x 1.0 face units around the mouth centre.
const cv::Size kMouthPatch(48, 32);
// Face region: brows to below the mouth.
const cv::Size kFacePatch(64, 64);
constexpr float kFaceTop = -0.6f;

const cv::HOGDescriptor& mouth_hog() {
  static const cv::HOGDescriptor hog(kMouthPatch, cv::Size(16, 16), cv::Size(8, 8), cv::Size(8, 8),
                                     9);
  return hog;
}
const cv::HOGDescriptor& face_hog() {
  static const cv::HOGDescriptor hog(kFacePatch, cv::Size(16, 16), cv::Size(16, 16), cv::Size(8, 8),
                                     9);
  return hog;
}

int hog_size(const cv::HOGDescriptor& hog) {
  return static_cast<int>(hog.getDescriptorSize());
}

void append_points(std::vector<float>& out, const FaceFrame& frame, const Landmarks& landmarks,
                   int first, int last) {
  for (int i = first; i <= last; ++i) {
    const cv::Point2f p = to_face_units(frame, landmarks.points_px[i]);
    out.push_back(p.x);
    out.push_back(p.y);
  }
}

void append_hog(std::vector<float>& out, const cv::HOGDescriptor& hog, const cv::Mat& patch) {
  std::vector<float> descriptor;
  hog.compute(patch, descriptor);
  out.insert(out.end(), descriptor.begin(), descriptor.end());
}

}  // namespace

FaceFrame face_frame(const Landmarks& landmarks) {
  const cv::Point2f left = mean_of(landmarks, 36, 6);
  const cv::Point2f right = mean_of(landmarks, 42, 6);
  const cv::Point2f u = right - left;
  FaceFrame frame;
  if (std::hypot(u.x, u.y) < 1e-3f) return frame;
  frame.valid = true;
  frame.origin_px = (left + right) * 0.5f;
  frame.u_axis_px = u;
  frame.v_axis_px = cv::Point2f(-u.y, u.x);
  return frame;
}

cv::Point2f to_face_units(const FaceFrame& frame, cv::Point2f point_px) {
  TOONFACE_CHECK(frame.valid, "to_face_units on a degenerate face frame");
  const cv::Point2f d = point_px - frame.origin_px;
  const float norm2 = frame.u_axis_px.dot(frame.u_axis_px);
  return {d.dot(frame.u_axis_px) / norm2, d.dot(frame.v_axis_px) / norm2};
}

int feature_count(const std::vector<FeatureBlock>& layout) {
  int n = 0;
  for (const FeatureBlock& b : layout) n += b.count;
  return n;
}

std::vector<FeatureBlock> smile_feature_layout() {
  return {{"mouth_points_48_67_face_units", 40},
          {"nose_base_points_31_35_face_units", 10},
          {"jaw_points_2_14_face_units", 26},
          {"mouth_hog_48x32_cell8_block16_stride8_bins9", hog_size(mouth_hog())}};
}

std::vector<FeatureBlock> emotion_feature_layout() {
  return {{"points_0_67_face_units", 136},
          {"face_hog_64x64_cell8_block16_stride16_bins9", hog_size(face_hog())}};
}

cv::Mat aligned_patch(const cv::Mat& gray, const FaceFrame& frame, cv::Point2f top_left,
                      cv::Size size_px, float px_per_unit) {
  TOONFACE_CHECK(gray.type() == CV_8UC1 && frame.valid, "aligned_patch needs CV_8UC1 and a frame");
  // Patch pixel (x, y) -> image: origin + (tl.u + x/ppu) U + (tl.v + y/ppu) V.
  const cv::Point2f du = frame.u_axis_px / px_per_unit;
  const cv::Point2f dv = frame.v_axis_px / px_per_unit;
  cv::Point2f corner =
      frame.origin_px + top_left.x * frame.u_axis_px + top_left.y * frame.v_axis_px;
  const double image_px_per_patch_px = std::hypot(du.x, du.y);

  cv::Mat source = gray;
  if (image_px_per_patch_px > 1.25) {
    // Area-filter the region first: warpAffine alone would alias.
    const cv::Point2f corners[4] = {
        corner, corner + du * static_cast<float>(size_px.width),
        corner + dv * static_cast<float>(size_px.height),
        corner + du * static_cast<float>(size_px.width) + dv * static_cast<float>(size_px.height)};
    float x0 = corners[0].x, x1 = x0, y0 = corners[0].y, y1 = y0;
    for (const auto& c : corners) {
      x0 = std::min(x0, c.x), x1 = std::max(x1, c.x), y0 = std::min(y0, c.y),
      y1 = std::max(y1, c.y);
    }
    const cv::Rect wanted(
        cv::Point(static_cast<int>(std::floor(x0)) - 2, static_cast<int>(std::floor(y0)) - 2),
        cv::Point(static_cast<int>(std::ceil(x1)) + 3, static_cast<int>(std::ceil(y1)) + 3));
    const cv::Rect roi = wanted & cv::Rect(0, 0, gray.cols, gray.rows);
    if (roi.width >= 2 && roi.height >= 2) {
      const double s = 1.0 / image_px_per_patch_px;
      cv::resize(gray(roi), source, cv::Size(), s, s, cv::INTER_AREA);
      const float sx = static_cast<float>(source.cols) / static_cast<float>(roi.width);
      const float sy = static_cast<float>(source.rows) / static_cast<float>(roi.height);
      corner = cv::Point2f((corner.x - static_cast<float>(roi.x) + 0.5f) * sx - 0.5f,
                           (corner.y - static_cast<float>(roi.y) + 0.5f) * sy - 0.5f);
      const cv::Point2f du_s(du.x * sx, du.y * sy), dv_s(dv.x * sx, dv.y * sy);
      const cv::Matx23f m(du_s.x, dv_s.x, corner.x, du_s.y, dv_s.y, corner.y);
      cv::Mat patch;
      cv::warpAffine(source, patch, m, size_px, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                     cv::BORDER_REPLICATE);
      return patch;
    }
    source = gray;
  }
  const cv::Matx23f m(du.x, dv.x, corner.x, du.y, dv.y, corner.y);
  cv::Mat patch;
  cv::warpAffine(source, patch, m, size_px, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_REPLICATE);
  return patch;
}

std::vector<float> smile_features(const cv::Mat& gray, const Landmarks& landmarks) {
  const FaceFrame frame = face_frame(landmarks);
  if (!frame.valid) return {};
  std::vector<float> out;
  out.reserve(static_cast<size_t>(feature_count(smile_feature_layout())));
  append_points(out, frame, landmarks, 48, 67);
  append_points(out, frame, landmarks, 31, 35);
  append_points(out, frame, landmarks, 2, 14);
  const cv::Point2f mouth = to_face_units(frame, mean_of(landmarks, 48, 20));
  const float w = static_cast<float>(kMouthPatch.width) / kPxPerUnit;
  const float h = static_cast<float>(kMouthPatch.height) / kPxPerUnit;
  append_hog(
      out, mouth_hog(),
      aligned_patch(gray, frame, {mouth.x - w / 2, mouth.y - h / 2}, kMouthPatch, kPxPerUnit));
  return out;
}

std::vector<float> emotion_features(const cv::Mat& gray, const Landmarks& landmarks) {
  const FaceFrame frame = face_frame(landmarks);
  if (!frame.valid) return {};
  std::vector<float> out;
  out.reserve(static_cast<size_t>(feature_count(emotion_feature_layout())));
  append_points(out, frame, landmarks, 0, 67);
  const float w = static_cast<float>(kFacePatch.width) / kPxPerUnit;
  append_hog(out, face_hog(),
             aligned_patch(gray, frame, {-w / 2, kFaceTop}, kFacePatch, kPxPerUnit));
  return out;
}

}  // namespace toonface::tracker
