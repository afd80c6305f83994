// Image features for the organ classes the landmarks say nothing about:
// hair, beard and moustache, glasses (docs/portrait.md, "Hair, beard and
// glasses").
//
// Each is measured in regions placed by the landmarks in the face's own
// frame (portrait/descriptors.hpp: origin between the eye centres, unit
// their distance, IOD), on the face resampled to a fixed 40 px per IOD, so
// a feature does not change with the face's size, place or roll. The same
// function measures a photo and a library variant's drawing
// (portrait/drawing.hpp), so the two are compared on one definition.
//
//   hair (fractions 0..1 of a region's pixels that look like hair: nearer
//   the hair colour than the skin's, CIEDE2000 < 20 from it and > 10 from
//   the skin): crown (0.9..1.35 IOD above the brows), fringe (0.15..0.6
//   above the brows, over the forehead), temples (beside the forehead,
//   outside the face's edge), sides (beside the cheeks, eye line to mouth),
//   below_jaw (beside the neck, below the jaw line). (Farther out the
//   regions held more background than hair on AFW's photos.)
//   beard (the median pixel's darkness below the skin, 0 = skin, 1 = as
//   dark as the hair): moustache (nose to upper lip), chin (lower lip to
//   chin), jaw (mouth corners to the jaw line); each band keeps off the
//   organs' edges, so an open mouth is not a beard.
//   glasses (fractions 0..1 of a region's pixels on a strong horizontal
//   edge, |dL/dy| > 5 per pixel at 40 px per IOD): bridge (between the eyes
//   at their height, where a frame's bridge crosses the nose), rims (below
//   each eye, where a frame's lower rim runs).
//
// A region less than half inside the photo gives NaN: unknown, left out of
// the match.
#pragma once

#include <array>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "portrait/colours.hpp"
#include "portrait/descriptors.hpp"

namespace toonface::portrait {

enum class ImageClass { kHair, kBeard, kGlasses };
inline constexpr int kImageClassCount = 3;
inline constexpr std::array<ImageClass, kImageClassCount> kImageClasses = {
    ImageClass::kHair, ImageClass::kBeard, ImageClass::kGlasses};

// "hair", "beard", "glasses": the names in files and reports.
std::string_view image_class_name(ImageClass c);
std::optional<ImageClass> image_class_from_name(std::string_view name);
// The feature names of a class, in the order measure_image_features() gives them.
std::span<const std::string_view> image_feature_names(ImageClass c);

// What the features are measured against: the face's skin and hair colours
// (hair unknown for a bald head, or hair the photo did not show: then the
// pixels darker than the skin by 20 L and unlike it count as hair), and the
// white balance the colours were sampled under.
struct FeatureColours {
  Lab skin;
  std::optional<Lab> hair;
  std::array<double, 3> gains{1, 1, 1};  // B, G, R
};
// From sampled colours: nullopt when the skin was not sampled (a grey photo,
// a face too small): then the image classes keep their defaults.
std::optional<FeatureColours> feature_colours(const FaceColours& sampled);

struct ImageFeatures {
  std::array<std::vector<double>, kImageClassCount> values;  // per class, per name; NaN unknown

  const std::vector<double>& of(ImageClass c) const { return values[static_cast<int>(c)]; }
};

// Requires `bgr` CV_8UC3 and the face's landmarks in its pixels; nullopt when
// the landmarks cannot be measured (describe()'s conditions). Any thread.
std::optional<ImageFeatures> measure_image_features(const cv::Mat& bgr, const FacePoints& face,
                                                    const FeatureColours& colours);

}  // namespace toonface::portrait
