#include "portrait/descriptors.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace toonface::portrait {
namespace {

constexpr std::array<std::string_view, kOrganCount> kOrganNames = {"face", "eyes", "brows", "nose",
                                                                   "mouth"};

// Face: how long it is for its width, how the jaw narrows toward the chin
// (square jaws stay wide, pointed and heart-shaped ones narrow), the chin's
// angle.
constexpr std::array<std::string_view, 4> kFaceNames = {"length_to_width", "jaw_taper",
                                                        "chin_taper", "chin_angle_deg"};
constexpr std::array<std::string_view, 4> kEyeNames = {"size", "openness", "tilt_deg", "spacing"};
constexpr std::array<std::string_view, 3> kBrowNames = {"arch", "slope_deg", "height"};
constexpr std::array<std::string_view, 2> kNoseNames = {"width", "length"};
constexpr std::array<std::string_view, 2> kMouthNames = {"width", "lip_fullness"};

constexpr std::array<int, 17> kFacePoints = {0, 1,  2,  3,  4,  5,  6,  7, 8,
                                             9, 10, 11, 12, 13, 14, 15, 16};
constexpr std::array<int, 10> kBrowPoints = {17, 18, 19, 20, 21, 22, 23, 24, 25, 26};
constexpr std::array<int, 9> kNosePoints = {27, 28, 29, 30, 31, 32, 33, 34, 35};
constexpr std::array<int, 12> kEyePoints = {36, 37, 38, 39, 40, 41, 42, 43, 44, 45, 46, 47};
constexpr std::array<int, 20> kMouthPoints = {48, 49, 50, 51, 52, 53, 54, 55, 56, 57,
                                              58, 59, 60, 61, 62, 63, 64, 65, 66, 67};

// iBUG 68's left-right relabelling.
constexpr std::array<int, kFacePointCount> kMirror = {
    16, 15, 14, 13, 12, 11, 10, 9,  8,  7,  6,  5,  4,  3,  2,  1,  0,  26, 25, 24, 23, 22, 21,
    20, 19, 18, 17, 27, 28, 29, 30, 35, 34, 33, 32, 31, 45, 44, 43, 42, 47, 46, 39, 38, 37, 36,
    41, 40, 54, 53, 52, 51, 50, 49, 48, 59, 58, 57, 56, 55, 64, 63, 62, 61, 60, 67, 66, 65};

Point mean_of(const FacePoints& p, int first, int count) {
  Point m;
  for (int i = first; i < first + count; ++i) {
    m.x += p[i].x;
    m.y += p[i].y;
  }
  return {m.x / count, m.y / count};
}

double distance(Point a, Point b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

double degrees(double radians) {
  return radians * 180.0 / std::numbers::pi;
}

// The points in the face's frame (see the header): origin between the eye
// centres, x along the eye line (image-left eye to image-right eye), y
// toward the chin, unit the eye centres' distance.
std::optional<FacePoints> face_frame(const FacePoints& points) {
  for (const Point& p : points)
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return std::nullopt;
  const Point left = mean_of(points, 36, 6);
  const Point right = mean_of(points, 42, 6);
  const double iod = distance(left, right);
  // Below this the frame is noise: a real face's eyes are >= 10 px apart,
  // and the spread of the other points tells how large its unit is.
  double extent = 0;
  for (const Point& p : points) extent = std::max(extent, distance(p, left));
  if (!(iod > 1e-6 * std::max(extent, 1.0))) return std::nullopt;
  const double ux = (right.x - left.x) / iod;
  const double uy = (right.y - left.y) / iod;
  const Point origin{(left.x + right.x) / 2, (left.y + right.y) / 2};
  FacePoints out;
  for (int i = 0; i < kFacePointCount; ++i) {
    const double dx = points[i].x - origin.x;
    const double dy = points[i].y - origin.y;
    // x along u; y along u turned +90 deg in image axes (y down): the chin.
    out[i] = {(dx * ux + dy * uy) / iod, (-dx * uy + dy * ux) / iod};
  }
  return out;
}

// The angle at `apex` between the rays to a and b, in degrees.
double angle_at(Point apex, Point a, Point b) {
  const double ax = a.x - apex.x, ay = a.y - apex.y, bx = b.x - apex.x, by = b.y - apex.y;
  return degrees(std::atan2(std::abs(ax * by - ay * bx), ax * bx + ay * by));
}

std::vector<double> face_descriptors(const FacePoints& f) {
  const double width = distance(f[0], f[16]);
  const double chin_depth = f[8].y;  // below the eye line
  return {chin_depth / width, distance(f[4], f[12]) / width,
          distance(f[6], f[10]) / distance(f[4], f[12]), angle_at(f[8], f[6], f[10])};
}

std::vector<double> eye_descriptors(const FacePoints& f) {
  const double face_width = distance(f[0], f[16]);
  const double width_l = distance(f[36], f[39]);
  const double width_r = distance(f[42], f[45]);
  const double height_l = (distance(f[37], f[41]) + distance(f[38], f[40])) / 2;
  const double height_r = (distance(f[43], f[47]) + distance(f[44], f[46])) / 2;
  // Tilt > 0: the outer corner is higher than the inner one (y is down).
  // Outer corners: 36 (image-left eye), 45 (image-right eye).
  const double tilt_l = degrees(std::atan2(f[39].y - f[36].y, f[39].x - f[36].x));
  const double tilt_r = degrees(std::atan2(f[42].y - f[45].y, f[45].x - f[42].x));
  return {(width_l + width_r) / 2 / face_width, (height_l / width_l + height_r / width_r) / 2,
          (tilt_l + tilt_r) / 2, 1.0 / face_width};
}

std::vector<double> brow_descriptors(const FacePoints& f) {
  // One brow: the arch is the highest of its middle points above the chord
  // from end to end, per chord length; the slope > 0 when the outer end is
  // the higher one; the height is its mean above the eye line.
  auto brow = [&](int outer, int inner, double& arch, double& slope) {
    const Point a = f[outer], b = f[inner];
    const double len = distance(a, b);
    double most = 0;
    for (int i = std::min(outer, inner) + 1; i < std::max(outer, inner); ++i) {
      // Above the chord: the side toward -y, whichever way the brow runs.
      const double cross = ((b.x - a.x) * (f[i].y - a.y) - (b.y - a.y) * (f[i].x - a.x)) / len;
      most = std::max(most, outer < inner ? -cross : cross);
    }
    arch = most / len;
    slope = degrees(std::atan2(b.y - a.y, std::abs(b.x - a.x)));
  };
  double arch_l = 0, slope_l = 0, arch_r = 0, slope_r = 0;
  brow(17, 21, arch_l, slope_l);
  brow(26, 22, arch_r, slope_r);
  double height = 0;
  for (int i = 17; i <= 26; ++i) height -= f[i].y;
  return {(arch_l + arch_r) / 2, (slope_l + slope_r) / 2, height / 10};
}

std::vector<double> nose_descriptors(const FacePoints& f) {
  return {distance(f[31], f[35]), f[33].y};
}

std::vector<double> mouth_descriptors(const FacePoints& f) {
  const double width = distance(f[48], f[54]);
  const double upper =
      (distance(f[50], f[61]) + distance(f[51], f[62]) + distance(f[52], f[63])) / 3;
  // iBUG: 55-59 run along the outer lower lip right to left, 65-67 the
  // inner one right to left too.
  const double lower =
      (distance(f[56], f[65]) + distance(f[57], f[66]) + distance(f[58], f[67])) / 3;
  return {width, (upper + lower) / width};
}

}  // namespace

std::string_view organ_name(Organ organ) {
  return kOrganNames[static_cast<int>(organ)];
}

std::optional<Organ> organ_from_name(std::string_view name) {
  for (Organ organ : kOrgans)
    if (organ_name(organ) == name) return organ;
  return std::nullopt;
}

// Per organ, in kOrgans order: its descriptor names, the landmarks it
// reads and the function that measures it.
struct OrganTable {
  std::span<const std::string_view> names;
  std::span<const int> points;
  std::vector<double> (*measure)(const FacePoints&);
};
const std::array<OrganTable, kOrganCount> kTables = {
    {{kFaceNames, kFacePoints, face_descriptors},
     {kEyeNames, kEyePoints, eye_descriptors},
     {kBrowNames, kBrowPoints, brow_descriptors},
     {kNoseNames, kNosePoints, nose_descriptors},
     {kMouthNames, kMouthPoints, mouth_descriptors}}};

std::span<const std::string_view> descriptor_names(Organ organ) {
  return kTables[static_cast<int>(organ)].names;
}

std::span<const int> organ_points(Organ organ) {
  return kTables[static_cast<int>(organ)].points;
}

std::optional<std::vector<double>> describe(Organ organ, const FacePoints& points) {
  const std::optional<FacePoints> f = face_frame(points);
  if (!f) return std::nullopt;
  std::vector<double> values = kTables[static_cast<int>(organ)].measure(*f);
  for (double v : values)
    if (!std::isfinite(v)) return std::nullopt;
  return values;
}

std::optional<FacePoints> in_face_frame(const FacePoints& points) {
  return face_frame(points);
}

std::optional<double> turn_measure(const FacePoints& points) {
  const std::optional<FacePoints> f = face_frame(points);
  if (!f) return std::nullopt;
  return std::abs((*f)[30].x);
}

FacePoints mirrored(const FacePoints& points) {
  FacePoints out;
  for (int i = 0; i < kFacePointCount; ++i) out[i] = {-points[kMirror[i]].x, points[kMirror[i]].y};
  return out;
}

}  // namespace toonface::portrait
