// The organ library's drawings as a picture: rig parts (docs/rig-format.md)
// filled and stroked into an image, front view, every parameter at rest.
//
// What it is for: the variants of the classes the landmarks do not describe
// (hair, beard, glasses) are measured on their own drawing by the same image
// features as a photo (portrait/image_features.hpp), so a drawing and a face
// are compared on one definition, as the landmark classes are. It is not
// the renderer (avatar/ draws the rig live; portrait/ does not depend on
// it): no blendshapes, views or anti-aliasing, which the measures do
// not need.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "portrait/descriptors.hpp"

namespace toonface::portrait {

// Where head units land in the picture: head (0, 0) at `origin_px`, y up in
// head units and down in pixels.
struct DrawingFrame {
  cv::Size size_px{256, 288};
  cv::Point2d origin_px{128, 150};
  double px_per_unit = 80;

  cv::Point2d to_px(const Point& head_units) const {
    return {origin_px.x + head_units.x * px_per_unit, origin_px.y - head_units.y * px_per_unit};
  }
};

// Draws `parts` (each a rig part object; "mirror_of" and "anchor_of" may
// name an earlier part of the list) over `canvas` (CV_8UC3, frame.size_px),
// in the order of their layer in `layers`, file order within a layer.
// Colours: "#rrggbb", "$key" from `palette`, a linear gradient as the mean
// of its two colours; opacity as at rest. Shapes: polygon, ellipse, band,
// path (an eyelid or a mouth is skipped: no library variant measured here
// has one); a "clip" cuts the part to its target's outline. Errors name
// the part and what it lacks. Any thread.
Status draw_parts(cv::Mat& canvas, const DrawingFrame& frame, const nlohmann::json& parts,
                  const std::vector<std::string>& layers,
                  const std::map<std::string, std::string>& palette);

}  // namespace toonface::portrait
