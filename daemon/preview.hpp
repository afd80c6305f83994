// `--preview`: a desktop window that shows the rendered avatar live.
//
// Rendering stays offscreen (OSMesa); the preview only displays the RGBA
// frames, in its own GLFW window and GL context on its own thread. The render
// loop hands frames over through a latest-value slot that never waits, so a
// slow or blocked window (a compositor, vsync, a minimised window) drops
// preview frames instead of stalling the output.
//
// Without a display the preview cannot open; callers report that and carry
// on without it (a daemon must not die for a missing window).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "common/image.hpp"
#include "common/result.hpp"

namespace toonface::daemon {

struct PreviewOptions {
  int width_px = 640;  // the window's initial size (the frame is scaled to fit)
  int height_px = 480;
  std::string title = "toonface preview";
};

class Preview {
 public:
  // Opens the window and starts its thread; waits until the window exists
  // or failed. Fails with one line saying why: "no display ($DISPLAY and
  // $WAYLAND_DISPLAY are not set)", or GLFW's own reason (glfwInit or window
  // creation failed). Only one Preview at a time (GLFW is process-global).
  static Result<std::unique_ptr<Preview>> open(const PreviewOptions& options);

  // Closes the window and joins its thread.
  virtual ~Preview() = default;

  // Render-loop thread: copies `rgba` (kRgba32) for the window and returns
  // at once; a frame the window has not drawn yet is replaced. Cost: one
  // copy of the frame.
  virtual void show(const ImageView& rgba) = 0;

  // Frames the window drew so far (any thread).
  virtual std::uint64_t frames_drawn() const = 0;
  // True once the user closed the window; show() then does nothing.
  virtual bool closed() const = 0;
};

// Why a preview cannot open here, before trying GLFW: the missing display,
// or "" when $DISPLAY or $WAYLAND_DISPLAY is set.
std::string preview_unavailable_reason();

}  // namespace toonface::daemon
