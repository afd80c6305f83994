// Organ descriptors: what a face's 68 landmarks say about the shape of each
// organ, for choosing its cartoon drawing (docs/portrait.md defines each one
// and says why).
//
// Every descriptor is measured in the face's own frame: the origin midway
// between the eye centres, x along the eye line, y at right angles to it
// toward the chin, lengths in units of the eye centres' distance (IOD) or as
// ratios. So a face's descriptors do not change with its size in the image,
// where it is, or its in-plane rotation (roll). The same functions measure a
// drawn variant, from the landmark points its drawing declares
// (portrait/organ_library.hpp), so a drawing and a face are compared on one
// definition.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace toonface::portrait {

inline constexpr int kFacePointCount = 68;

// A point in image convention: x to the right, y down; any unit.
struct Point {
  double x = 0;
  double y = 0;
};

// The 68 landmarks in iBUG order ("left" eye = the image's left, 36-41).
using FacePoints = std::array<Point, kFacePointCount>;

// The organ classes described by landmarks. (Hair, beard and glasses are
// described from the image: portrait/image_features.hpp.)
enum class Organ { kFace, kEyes, kBrows, kNose, kMouth };
inline constexpr int kOrganCount = 5;
inline constexpr std::array<Organ, kOrganCount> kOrgans = {
    Organ::kFace, Organ::kEyes, Organ::kBrows, Organ::kNose, Organ::kMouth};

// "face", "eyes", "brows", "nose", "mouth": the names in files and reports.
std::string_view organ_name(Organ organ);
std::optional<Organ> organ_from_name(std::string_view name);

// The descriptor names of an organ, in the order describe() returns them.
std::span<const std::string_view> descriptor_names(Organ organ);

// The landmark indices an organ's descriptors read, besides the eye
// centres (36-47) every frame needs. A variant's drawing declares these.
std::span<const int> organ_points(Organ organ);

// The organ's descriptors, in descriptor_names() order.
// Requires nothing of the points; returns nullopt when they cannot be
// measured: a non-finite point, or eye centres (nearly) on top of each
// other. Any thread.
std::optional<std::vector<double>> describe(Organ organ, const FacePoints& points);

// The points in the face's own frame (the header's first paragraph):
// origin between the eye centres, x along the eye line, y toward the chin,
// unit the eye centres' distance. nullopt as describe().
std::optional<FacePoints> in_face_frame(const FacePoints& points);

// How far the face is turned left or right, by its landmarks alone: the
// nose tip's (30) offset from the eye midline in IOD, about 0.01 per degree
// of yaw. Turned faces foreshorten every width, so the stats and the
// portrait take faces up to kMaxFrontalTurn (about 15 degrees).
// nullopt as describe().
inline constexpr double kMaxFrontalTurn = 0.15;
std::optional<double> turn_measure(const FacePoints& points);

// The points mirrored about the vertical axis, relabelled so that each index
// means the same feature again (the image-left eye is 36-41 both before and
// after). A face and its mirror image have the same descriptors.
FacePoints mirrored(const FacePoints& points);

}  // namespace toonface::portrait
