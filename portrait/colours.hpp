// The portrait's colours, sampled from the photo where the landmarks say
// each organ is (docs/portrait.md, "Colours").
#pragma once

#include <array>
#include <map>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "portrait/descriptors.hpp"

namespace toonface::portrait {

// CIE L*a*b* (D65): L 0..100.
struct Lab {
  double l = 0, a = 0, b = 0;
};

// One sampled colour: what the photo shows, corrected for its white balance.
struct SampledColour {
  Lab lab;
  std::string hex;  // "#rrggbb" (sRGB)
  int pixels = 0;   // how many pixels the median is of
};

// Per palette key that the photo can tell: "skin", "lips", "brows", "hair",
// "iris" (only where the eyes are large enough to show one). Keys the
// photo cannot tell are left out: the library's defaults stay.
struct FaceColours {
  std::map<std::string, SampledColour> sampled;
  // The white balance applied: per channel gains (B, G, R) that make the
  // frame's bright, nearly neutral pixels grey, clamped to 0.85..1.18
  // (1, 1, 1 when the frame has too few of them).
  std::array<double, 3> gains{1, 1, 1};
  // A photo without colour (a grey one): nothing is sampled, the library's
  // colours stay.
  bool grey_photo = false;
};

// Requires `bgr` CV_8UC3 and the face's landmarks in its pixels. Any thread.
FaceColours sample_colours(const cv::Mat& bgr, const FacePoints& face);

// The palette colours a portrait takes from the sampled ones, with the
// shades the library draws with derived from them (skin_shade from skin,
// hair_light and hair_ink from hair, mouth from lips, iris_dark and
// iris_light from iris).
std::map<std::string, std::string> palette_from(const FaceColours& colours);

// CIEDE2000 colour difference (Sharma, Wu, Dalal 2005). 1 is about the
// smallest difference people see; issue 16's "same colour" is < 5.
double ciede2000(const Lab& x, const Lab& y);

bool is_hex_colour(std::string_view text);  // "#rrggbb"
Lab lab_from_hex(const std::string& hex);   // requires is_hex_colour(hex)
std::string hex_from_lab(const Lab& lab);   // clamped into sRGB

}  // namespace toonface::portrait
