// A contact sheet of a rig: a yaw x pitch grid, then rows of expressions.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "avatar/renderer.hpp"
#include "avatar/rig.hpp"
#include "avatar/rig_params.hpp"
#include "common/result.hpp"

namespace toonface::avatar {

struct SheetCell {
  std::string label;
  RigParams params;
};

// Yaw -30..30 x pitch -20..20 in 15/10 degree steps (row-major, pitch
// falling down the rows), then the expressions, `columns` per row. For a
// premium rig (rig->premium) its key grid instead of the yaw x pitch one:
// a row per latitude (from above first), a cell per longitude (yaw =
// longitude, pitch = -latitude), kSheetColumns to a row.
std::vector<SheetCell> sheet_cells(const Rig* rig = nullptr);
inline constexpr int kSheetColumns = 5;

struct SheetImage {
  int width_px = 0;
  int height_px = 0;
  std::vector<std::uint8_t> rgba;  // top-down, straight alpha
  std::vector<SheetCell> cells;    // what each cell shows, row-major
};

// Renders every cell at cell size (settings.width_px x height_px) with one
// renderer and tiles them. Fails like Renderer::create. Call on one thread.
Result<SheetImage> render_sheet(const RenderSettings& cell_settings);

}  // namespace toonface::avatar
