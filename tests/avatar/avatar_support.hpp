// Shared helpers for the avatar tests: shipped rigs, renderers, masks.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "avatar/renderer.hpp"
#include "avatar/rig.hpp"

namespace toonface::avatar::testing {

inline Rig shipped_rig(const std::string& name) {
  auto rig = load_rig(std::string(TOONFACE_SOURCE_DIR) + "/models/rigs/" + name + ".json");
  EXPECT_TRUE(rig.ok()) << (rig.ok() ? "" : rig.error().message);
  return rig.ok() ? std::move(rig).value() : Rig{};
}

inline std::unique_ptr<Renderer> make_renderer(Rig rig, int width, int height,
                                               std::array<int, 4> bg = {48, 160, 96, 255},
                                               bool antialias = true) {
  RenderSettings settings;
  settings.width_px = width;
  settings.height_px = height;
  settings.background_rgba = bg;
  settings.antialias = antialias;
  auto renderer = Renderer::create(settings, std::move(rig));
  EXPECT_TRUE(renderer.ok()) << (renderer.ok() ? "" : renderer.error().message);
  if (!renderer.ok()) return nullptr;
  return std::move(renderer).value();
}

// A deep copy of the view as an OpenCV RGBA image.
inline cv::Mat render_mat(Renderer& renderer, const RigParams& params) {
  const ImageView view = renderer.render(params);
  EXPECT_EQ(view.format, PixelFormat::kRgba32);
  cv::Mat wrapped(view.height_px, view.width_px, CV_8UC4, const_cast<std::uint8_t*>(view.data),
                  static_cast<std::size_t>(view.stride_bytes));
  return wrapped.clone();
}

inline void write_png(const std::string& path, const cv::Mat& rgba) {
  cv::Mat bgra;
  cv::cvtColor(rgba, bgra, cv::COLOR_RGBA2BGRA);
  cv::imwrite(path, bgra);
}

inline cv::Mat read_png(const std::string& path) {
  cv::Mat bgra = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (bgra.empty()) return bgra;
  cv::Mat rgba;
  cv::cvtColor(bgra, rgba, bgra.channels() == 4 ? cv::COLOR_BGRA2RGBA : cv::COLOR_BGR2RGBA);
  return rgba;
}

// Paints the named parts (fill and stroke) in one flat marker colour, so a
// test can count exactly the pixels they show.
inline Rig with_marker(Rig rig, std::initializer_list<std::string> parts, Rgba marker) {
  for (const std::string& name : parts) {
    const int i = rig.part_index(name);
    EXPECT_GE(i, 0) << "no part " << name;
    if (i < 0) continue;
    for (Rgba& c : rig.parts[i].colours) c = marker;
    rig.parts[i].opacity = {-1, {0}, {1}};
  }
  return rig;
}

inline constexpr Rgba kMarker = {1.0f, 0.0f, 1.0f, 1.0f};  // magenta, in no rig

// Pixels within `tolerance` (per channel, 0..255) of an opaque colour.
inline cv::Mat mask_of(const cv::Mat& rgba, Rgba colour, int tolerance = 6) {
  const cv::Scalar c(colour.r * 255, colour.g * 255, colour.b * 255, 255);
  cv::Mat mask;
  cv::inRange(rgba, c - cv::Scalar::all(tolerance), c + cv::Scalar::all(tolerance), mask);
  return mask;
}

inline int count_of(const cv::Mat& rgba, Rgba colour) {
  return cv::countNonZero(mask_of(rgba, colour));
}

inline double mean_abs_diff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  const cv::Scalar m = cv::mean(diff);
  return (m[0] + m[1] + m[2]) / 3;
}

}  // namespace toonface::avatar::testing
