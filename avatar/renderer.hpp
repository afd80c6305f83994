// Offscreen renderer of the cartoon rig (OSMesa, gallium llvmpipe).
#pragma once

#include <array>
#include <memory>
#include <string>

#include "avatar/rig.hpp"
#include "avatar/rig_params.hpp"
#include "common/image.hpp"
#include "common/result.hpp"

namespace toonface::avatar {

struct RenderSettings {
  int width_px = 640;   // 16..1920
  int height_px = 480;  // 16..1080
  // Background RGBA 0..255; alpha 0 gives a transparent background.
  std::array<int, 4> background_rgba = {48, 160, 96, 255};
  // Analytic edge coverage in the fragment shader (no extra triangles).
  bool antialias = true;
  // The rig file; empty: the built-in "kid" (builtin_rig_path()).
  std::string rig_path;
  // A premium rig's ink (its outlines), RGB 0..255: the sketches' brown-black.
  std::array<int, 3> ink_rgb = {0x3a, 0x2a, 0x24};
};

// Owns an OSMesa context. Not thread-safe: create, render and destroy on the
// same thread (the context is current on it).
class Renderer {
 public:
  // Fails (with a message) when the settings are out of range, OSMesa cannot
  // create a context, or the driver is softpipe rather than llvmpipe.
  // Also fails when the rig file does not load (the loader's message).
  static Result<std::unique_ptr<Renderer>> create(const RenderSettings& settings);
  // With a rig already loaded (settings.rig_path is ignored).
  static Result<std::unique_ptr<Renderer>> create(const RenderSettings& settings, Rig rig);
  virtual ~Renderer() = default;

  // Draws one frame. The view is top-down RGBA (kRgba32) and stays valid
  // until the next render() or the renderer's destruction.
  virtual ImageView render(const RigParams& params) = 0;

  // Render-loop thread (the one that calls render()). From the next render()
  // on the renderer draws `rig`; over the next `fade_frames` renders (0: at
  // once) the old rig's picture fades into the new one's, both drawn and
  // mixed, so a switch (the portrait replacing the generic rig) does not
  // jump. Costs one scene set-up (SceneBuilder), not a context or shaders.
  virtual void replace_rig(Rig rig, int fade_frames) = 0;

  virtual const std::string& gl_renderer() const = 0;  // GL_RENDERER string
  // Triangles in the last frame (for benchmarks).
  virtual std::size_t last_triangle_count() const { return 0; }
};

}  // namespace toonface::avatar
