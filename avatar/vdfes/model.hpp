// A built VDFES model (docs/vdfes.md, "The model file"): the base model's
// connectivity, every key view's vertex positions and the action shapes'
// offsets, as `toonface vdfes build` writes it and the premium rig reads
// it. A value type: the poser and the renderer only read it.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/result.hpp"

namespace toonface::vdfes {

inline constexpr int kModelVersion = 1;
inline constexpr std::string_view kModelMagic = "TFVDFES\n";  // 8 bytes

struct ModelComponent {
  std::string name;
  int parent = -1;                       // an index into Model::components, -1 for the root
  std::array<float, 3> colour{1, 1, 1};  // sRGB 0..1
  bool closed = false;                   // a closed surface; else a patch with a boundary
  bool contours = false;                 // its contours inked (closed surfaces, extrusions)
  bool gaze = false;                     // follows the gaze within its parent (a pupil)
  int first_vertex = 0;                  // its vertices are [first, first + count)
  int vertex_count = 0;
  std::vector<std::array<int, 3>> triangles;  // model-wide indices, counter-clockwise outside
  std::vector<int> boundary;                  // a patch's boundary loop, model-wide indices
};

// A local action shape (blink per eye, brow raise per side, jaw open): per
// key view, offsets from the neutral key of the vertices of the components
// it changes.
struct ModelAction {
  std::string name;             // its expression set's: "blink_r"
  std::vector<int> components;  // the components it changes, ascending
  std::vector<int> vertices;    // their vertices, model-wide, ascending
  // Per key view (Model::key_index()), 3 floats per entry of `vertices`.
  std::vector<std::vector<float>> offsets;
};

struct Model {
  std::string character;
  std::vector<double> latitudes_deg;   // the key grid, ascending
  std::vector<double> longitudes_deg;  // ascending, mirrored views included
  int vertex_count = 0;
  std::vector<ModelComponent> components;  // parents first
  // Per key view, 3 floats (head units: x right, y up, z toward the viewer)
  // per vertex: keys[key_index(i_lat, i_lon)].
  std::vector<std::vector<float>> keys;
  std::vector<ModelAction> actions;
  // The sources it was built from: file name and FNV-1a 64 of its bytes.
  std::vector<std::pair<std::string, std::string>> provenance;

  std::size_t key_index(std::size_t i_lat, std::size_t i_lon) const {
    return i_lat * longitudes_deg.size() + i_lon;
  }
  int action_index(std::string_view name) const;  // -1 when absent
};

// The file's bytes: the magic, the version (u32), the header's length (u32)
// and the header (JSON: the grid, the components, the actions, the
// provenance and every array's count), the arrays (little-endian int32
// triangles and boundaries, float32 keys and offsets, each 4-byte aligned),
// and the FNV-1a 64 of everything before it (u64). Deterministic: the same
// model gives the same bytes. Any thread.
std::string serialize_model(const Model& model);

// The model in `bytes` (the file `origin`). Every problem is one error
// naming the file: too short or truncated, not a model file, a version other
// than kModelVersion, a checksum that does not match, a header that is not
// JSON or lacks a key, counts that disagree with the bytes, an index out of
// range, a non-finite position, a grid that is not ascending. Any thread.
Result<Model> parse_model(std::string_view bytes, const std::string& origin);
Result<Model> read_model(const std::string& path);

// FNV-1a, 64 bits: the checksum and the provenance hashes (not for
// security: a check against truncation and editing mistakes).
std::uint64_t fnv1a64(std::string_view bytes);
std::string fnv1a64_hex(std::string_view bytes);  // 16 lower-case hex digits

}  // namespace toonface::vdfes
