#include "portrait/colours.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "common/check.hpp"
#include "common/stats.hpp"

namespace toonface::portrait {
namespace {

// sRGB (0..1) <-> CIE L*a*b* under D65, by the standard formulas: a few
// lines, and OpenCV's own conversion rounds 8-bit Lab to integers.
double linear(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}
double gamma(double c) {
  return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
}
constexpr double kXn = 0.95047, kYn = 1.0, kZn = 1.08883;

Lab lab_from_rgb(double r, double g, double b) {
  r = linear(r), g = linear(g), b = linear(b);
  const double x = (0.4124 * r + 0.3576 * g + 0.1805 * b) / kXn;
  const double y = (0.2126 * r + 0.7152 * g + 0.0722 * b) / kYn;
  const double z = (0.0193 * r + 0.1192 * g + 0.9505 * b) / kZn;
  auto f = [](double t) {
    return t > 216.0 / 24389 ? std::cbrt(t) : (24389.0 / 27 * t + 16) / 116;
  };
  return {116 * f(y) - 16, 500 * (f(x) - f(y)), 200 * (f(y) - f(z))};
}

std::array<double, 3> rgb_from_lab(const Lab& lab) {
  const double fy = (lab.l + 16) / 116, fx = fy + lab.a / 500, fz = fy - lab.b / 200;
  auto inv = [](double t) {
    return t * t * t > 216.0 / 24389 ? t * t * t : (116 * t - 16) / (24389.0 / 27);
  };
  const double x = inv(fx) * kXn, y = inv(fy) * kYn, z = inv(fz) * kZn;
  const double r = 3.2406 * x - 1.5372 * y - 0.4986 * z;
  const double g = -0.9689 * x + 1.8758 * y + 0.0415 * z;
  const double b = 0.0557 * x - 0.2040 * y + 1.0570 * z;
  auto out = [](double c) { return std::clamp(gamma(std::clamp(c, 0.0, 1.0)), 0.0, 1.0); };
  return {out(r), out(g), out(b)};
}

cv::Point px(const Point& p) {
  return {static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))};
}

std::vector<cv::Point> polygon(const FacePoints& f, std::initializer_list<int> indices) {
  std::vector<cv::Point> out;
  for (int i : indices) out.push_back(px(f[i]));
  return out;
}

// The polygon shrunk toward its centroid: its edges (a jaw line, a nostril
// shadow) are where a sample goes wrong first.
std::vector<cv::Point> shrunk(const FacePoints& f, std::initializer_list<int> indices,
                              double keep) {
  Point c;
  for (int i : indices) c.x += f[i].x, c.y += f[i].y;
  c.x /= static_cast<double>(indices.size());
  c.y /= static_cast<double>(indices.size());
  std::vector<cv::Point> out;
  for (int i : indices)
    out.push_back(px({c.x + keep * (f[i].x - c.x), c.y + keep * (f[i].y - c.y)}));
  return out;
}

struct Pixels {
  std::vector<Lab> lab;
};

Pixels pixels_under(const cv::Mat& bgr, const cv::Mat& mask, const std::array<double, 3>& gains) {
  Pixels out;
  for (int y = 0; y < bgr.rows; ++y) {
    const auto* row = bgr.ptr<cv::Vec3b>(y);
    const auto* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      if (m[x] == 0) continue;
      const double b = std::min(1.0, row[x][0] / 255.0 * gains[0]);
      const double g = std::min(1.0, row[x][1] / 255.0 * gains[1]);
      const double r = std::min(1.0, row[x][2] / 255.0 * gains[2]);
      out.lab.push_back(lab_from_rgb(r, g, b));
    }
  }
  return out;
}

SampledColour median_colour(const std::vector<Lab>& lab) {
  std::vector<double> l, a, b;
  for (const Lab& p : lab) l.push_back(p.l), a.push_back(p.a), b.push_back(p.b);
  SampledColour c;
  c.lab = {median(l), median(a), median(b)};
  c.hex = hex_from_lab(c.lab);
  c.pixels = static_cast<int>(lab.size());
  return c;
}

// The darkest `fraction` of the pixels by lightness (brow hairs over skin,
// an iris in its white).
std::vector<Lab> darkest(std::vector<Lab> lab, double fraction) {
  std::sort(lab.begin(), lab.end(), [](const Lab& x, const Lab& y) { return x.l < y.l; });
  lab.resize(std::max<std::size_t>(
      1, static_cast<std::size_t>(static_cast<double>(lab.size()) * fraction)));
  return lab;
}

// White balance from the bright pixels that are nearly neutral already
// (saturation under 0.2: whites and light greys a camera should have made
// grey, under a colour cast): their mean is made grey. Skin is never one of
// them (its saturation is 0.25-0.5), so a face lit warm keeps its colour; a
// photo without such pixels is left as it is. (Gray-world, the mean of the
// frame, is thrown by a coloured wall; the brightest pixels alone by a
// bright face.)
std::array<double, 3> white_balance_gains(const cv::Mat& bgr) {
  const int step = std::max(1, (bgr.rows * bgr.cols) / 200000);  // ~200k pixels at most
  std::array<double, 3> sum{0, 0, 0};
  int n = 0, k = 0, seen = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    const auto* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x, ++k) {
      if (k % step != 0) continue;
      ++seen;
      const cv::Vec3b p = row[x];
      const int hi = std::max({p[0], p[1], p[2]}), lo = std::min({p[0], p[1], p[2]});
      if (hi >= 250 || hi < 150 || (hi - lo) > 0.2 * hi) continue;
      for (int c = 0; c < 3; ++c) sum[c] += p[c];
      ++n;
    }
  }
  if (n < 200 || n * 100 < seen) return {1, 1, 1};  // under 1% of the frame: nothing to trust
  const double grey = (sum[0] + sum[1] + sum[2]) / 3;
  std::array<double, 3> gains{};
  for (int c = 0; c < 3; ++c) gains[c] = std::clamp(grey / std::max(sum[c], 1.0), 0.85, 1.18);
  return gains;
}

// Whether (nearly) every pixel has equal channels: a grey photo stored as
// colour (JPEG's chroma rounding leaves a level or two).
bool is_grey(const cv::Mat& bgr) {
  const int step = std::max(1, (bgr.rows * bgr.cols) / 50000);
  int n = 0, grey = 0, k = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    const auto* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x, ++k) {
      if (k % step != 0) continue;
      const cv::Vec3b p = row[x];
      ++n;
      grey += std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]}) <= 3;
    }
  }
  return n > 0 && grey >= n * 98 / 100;
}

Lab shifted(const Lab& c, double dl, double chroma = 1.0) {
  return {std::clamp(c.l + dl, 0.0, 100.0), c.a * chroma, c.b * chroma};
}

}  // namespace

std::string hex_from_lab(const Lab& lab) {
  const auto rgb = rgb_from_lab(lab);
  char text[8];
  std::snprintf(text, sizeof text, "#%02x%02x%02x", static_cast<int>(std::lround(rgb[0] * 255)),
                static_cast<int>(std::lround(rgb[1] * 255)),
                static_cast<int>(std::lround(rgb[2] * 255)));
  return text;
}

bool is_hex_colour(std::string_view text) {
  return text.size() == 7 && text[0] == '#' &&
         std::all_of(text.begin() + 1, text.end(),
                     [](char c) { return std::isxdigit(static_cast<unsigned char>(c)) != 0; });
}

Lab lab_from_hex(const std::string& hex) {
  TOONFACE_CHECK(is_hex_colour(hex), "lab_from_hex(): expected #rrggbb, got " + hex);
  const long v = std::strtol(hex.c_str() + 1, nullptr, 16);
  return lab_from_rgb(((v >> 16) & 255) / 255.0, ((v >> 8) & 255) / 255.0, (v & 255) / 255.0);
}

FaceColours sample_colours(const cv::Mat& bgr, const FacePoints& f) {
  TOONFACE_CHECK(bgr.type() == CV_8UC3, "sample_colours(): expected a BGR image");
  FaceColours out;
  out.grey_photo = is_grey(bgr);
  if (out.grey_photo) return out;
  out.gains = white_balance_gains(bgr);
  Point left, right;
  for (int i = 0; i < 6; ++i) {
    left.x += f[36 + i].x / 6, left.y += f[36 + i].y / 6;
    right.x += f[42 + i].x / 6, right.y += f[42 + i].y / 6;
  }
  const double iod = std::hypot(right.x - left.x, right.y - left.y);  // the eye centres' distance
  auto mask_of = [&](const std::vector<std::vector<cv::Point>>& polys) {
    cv::Mat m = cv::Mat::zeros(bgr.size(), CV_8UC1);
    cv::fillPoly(m, polys, cv::Scalar(255));
    return m;
  };
  auto keep = [&](const std::string& key, std::vector<Lab> lab, int min_pixels) {
    if (static_cast<int>(lab.size()) >= min_pixels) out.sampled[key] = median_colour(lab);
  };

  // Skin: both cheeks, between the jaw, the nose and the lower lids.
  const cv::Mat cheeks = mask_of({shrunk(f, {1, 2, 3, 4, 48, 31, 40, 41}, 0.6),
                                  shrunk(f, {15, 14, 13, 12, 54, 35, 47, 46}, 0.6)});
  const Pixels skin = pixels_under(bgr, cheeks, out.gains);
  keep("skin", skin.lab, 20);

  // Lips: between the outer and the inner lip lines.
  cv::Mat lips = mask_of({polygon(f, {48, 49, 50, 51, 52, 53, 54, 55, 56, 57, 58, 59})});
  cv::fillPoly(lips,
               std::vector<std::vector<cv::Point>>{polygon(f, {60, 61, 62, 63, 64, 65, 66, 67})},
               cv::Scalar(0));
  keep("lips", pixels_under(bgr, lips, out.gains).lab, 15);

  // Brows: a band along each brow line, its darker half (the hairs).
  cv::Mat brows = cv::Mat::zeros(bgr.size(), CV_8UC1);
  const int thickness = std::max(2, static_cast<int>(std::lround(0.12 * iod)));
  cv::polylines(brows, std::vector<std::vector<cv::Point>>{polygon(f, {17, 18, 19, 20, 21})}, false,
                cv::Scalar(255), thickness);
  cv::polylines(brows, std::vector<std::vector<cv::Point>>{polygon(f, {22, 23, 24, 25, 26})}, false,
                cv::Scalar(255), thickness);
  const Pixels brow = pixels_under(bgr, brows, out.gains);
  keep("brows", darkest(brow.lab, 0.4), 10);

  // Iris: the darker third of each eye's opening, once an eye is 24 px wide.
  if (iod * 0.5 >= 24) {
    const cv::Mat eyes =
        mask_of({polygon(f, {36, 37, 38, 39, 40, 41}), polygon(f, {42, 43, 44, 45, 46, 47})});
    const Pixels eye = pixels_under(bgr, eyes, out.gains);
    keep("iris", darkest(eye.lab, 0.33), 30);
  }

  // Hair: a band from 0.9 to 1.35 eye distances above the brows (the top of
  // the forehead and the crown's front: hair for most people, skin for a
  // bald head): the pixels unlike the skin. Under a third of them: no hair
  // to speak of there, and the default stays.
  if (out.sampled.contains("skin") && iod > 0) {
    const Point u{(right.x - left.x) / iod, (right.y - left.y) / iod};
    const Point up{u.y, -u.x};  // toward the forehead
    const Point mid{(left.x + right.x) / 2, (left.y + right.y) / 2};
    auto at = [&](double along, double above) {
      return px({mid.x + along * iod * u.x + above * iod * up.x,
                 mid.y + along * iod * u.y + above * iod * up.y});
    };
    // Where the brows are sets where the forehead starts.
    double brow_above = 0;
    for (int i = 17; i <= 26; ++i)
      brow_above += ((f[i].x - mid.x) * up.x + (f[i].y - mid.y) * up.y) / iod / 10;
    const double lo = std::max(0.2, brow_above) + 0.9, hi = lo + 0.45;
    const cv::Mat band = mask_of({{at(-0.7, lo), at(0.7, lo), at(0.7, hi), at(-0.7, hi)}});
    const Pixels region = pixels_under(bgr, band, out.gains);
    std::vector<Lab> unlike;
    for (const Lab& p : region.lab)
      if (ciede2000(p, out.sampled["skin"].lab) > 12) unlike.push_back(p);
    if (!region.lab.empty() && unlike.size() * 3 >= region.lab.size()) keep("hair", unlike, 20);
  }
  return out;
}

std::map<std::string, std::string> palette_from(const FaceColours& colours) {
  std::map<std::string, std::string> p;
  const auto& s = colours.sampled;
  if (const auto it = s.find("skin"); it != s.end()) {
    p["skin"] = it->second.hex;
    p["skin_shade"] = hex_from_lab(shifted(it->second.lab, -7, 1.1));
  }
  if (const auto it = s.find("hair"); it != s.end()) {
    p["hair"] = it->second.hex;
    p["hair_light"] = hex_from_lab(shifted(it->second.lab, 7));
    p["hair_ink"] = hex_from_lab(shifted(it->second.lab, -std::min(25.0, it->second.lab.l * 0.45)));
  }
  if (const auto it = s.find("brows"); it != s.end()) p["brows"] = it->second.hex;
  if (const auto it = s.find("lips"); it != s.end()) {
    p["lips"] = it->second.hex;
    p["mouth"] = hex_from_lab(shifted(it->second.lab, -18, 1.15));
  }
  if (const auto it = s.find("iris"); it != s.end()) {
    p["iris_dark"] = hex_from_lab(shifted(it->second.lab, -8));
    p["iris_light"] = hex_from_lab(shifted(it->second.lab, 14));
  }
  return p;
}

double ciede2000(const Lab& x, const Lab& y) {
  // Sharma, Wu and Dalal, "The CIEDE2000 color-difference formula:
  // implementation notes, supplementary test data, and mathematical
  // observations" (2005), with kL = kC = kH = 1.
  constexpr double pi = std::numbers::pi;
  auto deg = [](double r) { return r * 180 / pi; };
  auto rad = [](double d) { return d * pi / 180; };
  const double c1 = std::hypot(x.a, x.b), c2 = std::hypot(y.a, y.b);
  const double cbar = (c1 + c2) / 2;
  const double c7 = std::pow(cbar, 7);
  const double g = 0.5 * (1 - std::sqrt(c7 / (c7 + std::pow(25.0, 7))));
  const double a1 = (1 + g) * x.a, a2 = (1 + g) * y.a;
  const double cp1 = std::hypot(a1, x.b), cp2 = std::hypot(a2, y.b);
  auto hue = [&](double b, double a) {
    if (b == 0 && a == 0) return 0.0;
    const double h = deg(std::atan2(b, a));
    return h < 0 ? h + 360 : h;
  };
  const double h1 = hue(x.b, a1), h2 = hue(y.b, a2);
  const double dl = y.l - x.l, dc = cp2 - cp1;
  double dh = 0;
  if (cp1 * cp2 != 0) {
    dh = h2 - h1;
    if (dh > 180) dh -= 360;
    if (dh < -180) dh += 360;
  }
  const double dH = 2 * std::sqrt(cp1 * cp2) * std::sin(rad(dh / 2));
  const double lbar = (x.l + y.l) / 2, cpbar = (cp1 + cp2) / 2;
  double hbar = h1 + h2;
  if (cp1 * cp2 != 0) {
    if (std::abs(h1 - h2) <= 180)
      hbar = (h1 + h2) / 2;
    else
      hbar = (h1 + h2 < 360) ? (h1 + h2 + 360) / 2 : (h1 + h2 - 360) / 2;
  }
  const double t = 1 - 0.17 * std::cos(rad(hbar - 30)) + 0.24 * std::cos(rad(2 * hbar)) +
                   0.32 * std::cos(rad(3 * hbar + 6)) - 0.20 * std::cos(rad(4 * hbar - 63));
  const double dtheta = 30 * std::exp(-std::pow((hbar - 275) / 25, 2));
  const double cp7 = std::pow(cpbar, 7);
  const double rc = 2 * std::sqrt(cp7 / (cp7 + std::pow(25.0, 7)));
  const double sl =
      1 + 0.015 * (lbar - 50) * (lbar - 50) / std::sqrt(20 + (lbar - 50) * (lbar - 50));
  const double sc = 1 + 0.045 * cpbar;
  const double sh = 1 + 0.015 * cpbar * t;
  const double rt = -std::sin(rad(2 * dtheta)) * rc;
  return std::sqrt((dl / sl) * (dl / sl) + (dc / sc) * (dc / sc) + (dH / sh) * (dH / sh) +
                   rt * (dc / sc) * (dH / sh));
}

}  // namespace toonface::portrait
