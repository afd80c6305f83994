// The premium rig's frame as triangles (design 2, "Rendering"): the model
// posed at the head's viewpoint with its action shapes, turned, and drawn
// as toon-shaded fills (colour per component, bands of the light fixed in
// camera space) and ink ribbons along the contours (edges between faces
// turned toward and away from the viewer) and every patch's boundary, for
// a depth-tested draw (fills, then ink over them).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "avatar/rig_params.hpp"
#include "avatar/vdfes/model.hpp"
#include "avatar/vdfes/poser.hpp"

namespace toonface::vdfes {

struct PremiumVertex {
  float x_px = 0, y_px = 0;      // top-left origin
  float depth = 0;               // -1 nearest .. 1 farthest
  float nx = 0, ny = 0, nz = 0;  // camera space; a fill's, zero for ink
  float across_px = 0;           // ink: signed distance from the ribbon's middle
  float half_px = 0;             // ink: half its width; 0 for a fill
  std::array<std::uint8_t, 4> rgba{};
};

struct PremiumFrame {
  // Triangles: the fills, then the ink (drawn after them, over them).
  std::span<const PremiumVertex> vertices;
  std::size_t fill_vertices = 0;
};

// Where the head sits in the frame (avatar::layout_for's): pixels per head
// unit and the head's centre.
struct PremiumLayout {
  double px_per_unit = 1;
  double centre_x_px = 0, centre_y_px = 0;
};

// Not thread-safe; one per renderer.
class PremiumScene {
 public:
  // Requires a parsed model (shared: scenes of one rig share it). Ink
  // ribbons `ink_px` wide in `ink_rgba`.
  PremiumScene(std::shared_ptr<const Model> model, PremiumLayout layout, double ink_px,
               std::array<std::uint8_t, 4> ink_rgba);

  // The frame for `params`: viewpoint (latitude, longitude) = (-pitch, yaw)
  // clamped to the grid for the shape, the turn itself not clamped; blink,
  // brow raise and jaw open from the eyes, brows and mouth, the pupils
  // following the gaze; roll turns the picture about the neck. Valid until
  // the next build().
  PremiumFrame build(const avatar::RigParams& params);

  // The action weights build() gives the model's actions for `params`
  // (per Model::actions): blink_r = 1 - eye_open_right, blink_l = 1 -
  // eye_open_left, brow_raise_r = brow_right, brow_raise_l = brow_left,
  // jaw_open = mouth_open; 0 for any other.
  std::vector<double> action_weights(const avatar::RigParams& params) const;

  const Model& model() const { return *model_; }

 private:
  std::shared_ptr<const Model> model_;
  PremiumLayout layout_;
  double ink_px_;
  std::array<std::uint8_t, 4> ink_rgba_;
  Poser poser_;
  // Per component, its edges (vertex pairs) and their faces (-1: a boundary).
  struct Edge {
    int a, b, left, right;
  };
  std::vector<std::vector<Edge>> edges_;
  std::vector<float> camera_;   // posed, turned: 3 floats per vertex
  std::vector<float> normals_;  // per vertex, camera space
  std::vector<PremiumVertex> fills_, ink_;
};

}  // namespace toonface::vdfes
