#include "avatar/sheet.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "avatar/vdfes/model.hpp"

namespace toonface::avatar {

std::vector<SheetCell> sheet_cells(const Rig* rig) {
  std::vector<SheetCell> cells;
  const auto degrees = [](double v) { return std::to_string(static_cast<int>(std::lround(v))); };
  if (rig != nullptr && rig->premium) {
    const auto& lat = rig->premium->latitudes_deg;
    const auto& lon = rig->premium->longitudes_deg;
    for (auto l = lat.rbegin(); l != lat.rend(); ++l) {
      for (const double g : lon) {
        RigParams p;
        p.yaw_deg = g;
        p.pitch_deg = -*l;
        cells.push_back({"lat " + degrees(*l) + " lon " + degrees(g), p});
      }
      while (cells.size() % kSheetColumns != 0) cells.push_back({"", RigParams{}});
    }
  } else {
    for (int pitch = 20; pitch >= -20; pitch -= 10) {
      for (int yaw = -30; yaw <= 30; yaw += 15) {
        RigParams p;
        p.yaw_deg = yaw;
        p.pitch_deg = pitch;
        cells.push_back({"yaw " + std::to_string(yaw) + " pitch " + std::to_string(pitch), p});
      }
    }
  }
  auto add = [&](std::string label, auto set) {
    RigParams p;
    set(p);
    cells.push_back({std::move(label), p});
  };
  add("neutral", [](RigParams&) {});
  add("blink", [](RigParams& p) { p.eye_open_left = p.eye_open_right = 0; });
  add("half closed", [](RigParams& p) { p.eye_open_left = p.eye_open_right = 0.5; });
  add("wink left", [](RigParams& p) { p.eye_open_left = 0; });
  add("brows up", [](RigParams& p) { p.brow_left = p.brow_right = 1; });
  add("mouth open 0.5", [](RigParams& p) { p.mouth_open = 0.5; });
  add("mouth open 1", [](RigParams& p) { p.mouth_open = 1; });
  add("smile", [](RigParams& p) { p.smile = 1; });
  add("laugh", [](RigParams& p) {
    p.smile = 1;
    p.mouth_open = 0.7;
    p.eye_open_left = p.eye_open_right = 0.6;
  });
  add("surprise", [](RigParams& p) {
    p.mouth_open = 0.8;
    p.mouth_wide = -0.6;
    p.brow_left = p.brow_right = 1;
  });
  add("mouth wide", [](RigParams& p) {
    p.mouth_wide = 1;
    p.mouth_open = 0.3;
  });
  add("gaze left", [](RigParams& p) { p.gaze_x = -1; });
  add("gaze right up", [](RigParams& p) {
    p.gaze_x = 1;
    p.gaze_y = 1;
  });
  add("roll 20", [](RigParams& p) { p.roll_deg = 20; });
  add("turn + talk", [](RigParams& p) {
    p.yaw_deg = 25;
    p.pitch_deg = -10;
    p.mouth_open = 0.6;
    p.smile = 0.5;
    p.breath = 1;
  });
  return cells;
}

Result<SheetImage> render_sheet(const RenderSettings& cell_settings) {
  auto rig =
      load_rig(cell_settings.rig_path.empty() ? builtin_rig_path("kid") : cell_settings.rig_path);
  if (!rig.ok()) return rig.error();
  const std::vector<SheetCell> cells = sheet_cells(&rig.value());
  auto renderer = Renderer::create(cell_settings, std::move(rig).value());
  if (!renderer.ok()) return renderer.error();
  const int cw = cell_settings.width_px, ch = cell_settings.height_px;
  const int rows = (static_cast<int>(cells.size()) + kSheetColumns - 1) / kSheetColumns;
  SheetImage sheet;
  sheet.width_px = cw * kSheetColumns;
  sheet.height_px = ch * rows;
  sheet.rgba.assign(static_cast<std::size_t>(sheet.width_px) * sheet.height_px * 4, 0);
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const ImageView view = renderer.value()->render(cells[k].params);
    const int x0 = static_cast<int>(k % kSheetColumns) * cw;
    const int y0 = static_cast<int>(k / kSheetColumns) * ch;
    for (int y = 0; y < ch; ++y) {
      std::memcpy(&sheet.rgba[(static_cast<std::size_t>(y0 + y) * sheet.width_px + x0) * 4],
                  view.data + static_cast<std::size_t>(y) * view.stride_bytes,
                  static_cast<std::size_t>(cw) * 4);
    }
    // A 1 px dark rule between cells keeps them apart in a viewer.
    for (int y = 0; y < ch; ++y) {
      std::uint8_t* px = &sheet.rgba[(static_cast<std::size_t>(y0 + y) * sheet.width_px + x0) * 4];
      px[0] = px[1] = px[2] = 40;
      px[3] = 255;
    }
    for (int x = 0; x < cw; ++x) {
      std::uint8_t* px = &sheet.rgba[(static_cast<std::size_t>(y0) * sheet.width_px + x0 + x) * 4];
      px[0] = px[1] = px[2] = 40;
      px[3] = 255;
    }
  }
  sheet.cells = cells;
  return sheet;
}

}  // namespace toonface::avatar
