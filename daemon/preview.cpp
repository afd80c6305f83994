#include "daemon/preview.hpp"

#define GLFW_INCLUDE_NONE
#include <GL/gl.h>
#include <GLFW/glfw3.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <future>
#include <mutex>
#include <optional>
#include <thread>
#include <type_traits>
#include <vector>

#include "common/check.hpp"
#include "daemon/latest_slot.hpp"

namespace toonface::daemon {
namespace {

// The GL entry points the preview uses, fetched from its own GLFW context.
// They are never linked: the process's GL symbols belong to OSMesa (the
// renderer), and calling those here would draw into the offscreen context.
struct Gl {
  void (*Viewport)(GLint, GLint, GLsizei, GLsizei) = nullptr;
  void (*ClearColor)(GLfloat, GLfloat, GLfloat, GLfloat) = nullptr;
  void (*Clear)(GLbitfield) = nullptr;
  void (*PixelStorei)(GLenum, GLint) = nullptr;
  void (*PixelZoom)(GLfloat, GLfloat) = nullptr;
  void (*WindowPos2i)(GLint, GLint) = nullptr;
  void (*DrawPixels)(GLsizei, GLsizei, GLenum, GLenum, const void*) = nullptr;

  bool load() {
    auto get = [](auto& fn, const char* name) {
      fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(glfwGetProcAddress(name));
      return fn != nullptr;
    };
    return get(Viewport, "glViewport") && get(ClearColor, "glClearColor") &&
           get(Clear, "glClear") && get(PixelStorei, "glPixelStorei") &&
           get(PixelZoom, "glPixelZoom") && get(WindowPos2i, "glWindowPos2i") &&
           get(DrawPixels, "glDrawPixels");
  }
};

struct Frame {
  std::vector<std::uint8_t> rgba;  // packed rows, top-down
  int width_px = 0;
  int height_px = 0;
};

// GLFW reports errors through a callback; the latest one explains a failed
// glfwInit or glfwCreateWindow. Only the preview thread calls GLFW.
std::mutex glfw_error_mutex;
std::string glfw_error;

void on_glfw_error(int /*code*/, const char* description) {
  std::lock_guard lock(glfw_error_mutex);
  glfw_error = description != nullptr ? description : "unknown GLFW error";
}

std::string take_glfw_error(const char* what) {
  std::lock_guard lock(glfw_error_mutex);
  std::string message = glfw_error.empty() ? std::string(what) : what + (": " + glfw_error);
  glfw_error.clear();
  return message;
}

class GlfwPreview final : public Preview {
 public:
  explicit GlfwPreview(const PreviewOptions& options) : options_(options) {}

  ~GlfwPreview() override {
    quit_ = true;
    frames_.close();
    if (thread_.joinable()) thread_.join();
  }

  // Starts the thread and waits for its window (or its failure).
  Status start() {
    std::promise<Status> opened;
    auto result = opened.get_future();
    thread_ = std::thread([this, p = std::move(opened)]() mutable { run(std::move(p)); });
    Status status = result.get();
    if (!status.ok()) thread_.join();
    return status;
  }

  void show(const ImageView& rgba) override {
    TOONFACE_CHECK(rgba.format == PixelFormat::kRgba32, "Preview::show needs an RGBA frame");
    if (closed_.load()) return;
    // Reuse a buffer the window gave back, so a steady stream allocates
    // nothing.
    Frame frame = spare_.try_take().value_or(Frame{});
    const std::size_t row_bytes = static_cast<std::size_t>(rgba.width_px) * 4;
    frame.rgba.resize(row_bytes * rgba.height_px);
    for (int y = 0; y < rgba.height_px; ++y)
      std::memcpy(frame.rgba.data() + row_bytes * y, rgba.row(y), row_bytes);
    frame.width_px = rgba.width_px;
    frame.height_px = rgba.height_px;
    frames_.publish(std::move(frame));
  }

  std::uint64_t frames_drawn() const override { return drawn_.load(); }
  bool closed() const override { return closed_.load(); }

 private:
  void run(std::promise<Status> opened) {
    glfwSetErrorCallback(on_glfw_error);
    if (glfwInit() != GLFW_TRUE) {
      opened.set_value(Error{take_glfw_error("glfwInit failed")});
      return;
    }
    // A legacy (compatibility) context: glDrawPixels is all it needs.
    glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_API);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 2);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 1);
    GLFWwindow* window = glfwCreateWindow(options_.width_px, options_.height_px,
                                          options_.title.c_str(), nullptr, nullptr);
    if (window == nullptr) {
      glfwTerminate();
      opened.set_value(Error{take_glfw_error("cannot create the window")});
      return;
    }
    glfwMakeContextCurrent(window);
    Gl gl;
    if (!gl.load()) {
      glfwDestroyWindow(window);
      glfwTerminate();
      opened.set_value(Error{"the window's OpenGL lacks glDrawPixels/glWindowPos2i"});
      return;
    }
    // The window's pace is its own; never let a vsync wait hold a frame.
    glfwSwapInterval(0);
    opened.set_value(Status{});

    std::optional<Frame> last;
    int last_fb_w = 0, last_fb_h = 0;
    while (!quit_.load() && glfwWindowShouldClose(window) == GLFW_FALSE) {
      // Wake for new frames, and often enough to stay responsive (moves,
      // resizes, the close button) when none come.
      std::optional<Frame> frame = frames_.take_for(std::chrono::milliseconds(50));
      glfwPollEvents();
      int fb_w = 0, fb_h = 0;
      glfwGetFramebufferSize(window, &fb_w, &fb_h);
      const bool resized = fb_w != last_fb_w || fb_h != last_fb_h;
      last_fb_w = fb_w;
      last_fb_h = fb_h;
      if (frame) {
        if (last) spare_.publish(std::move(*last));
        last = std::move(frame);
      }
      if (!last || (!frame && !resized) || fb_w <= 0 || fb_h <= 0) continue;  // minimised
      draw(gl, fb_w, fb_h, *last);
      glfwSwapBuffers(window);
      if (frame) ++drawn_;
    }
    closed_ = true;
    glfwDestroyWindow(window);
    glfwTerminate();
  }

  // Fits the frame into the window, keeping its aspect ratio.
  static void draw(const Gl& gl, int fb_w, int fb_h, const Frame& frame) {
    gl.Viewport(0, 0, fb_w, fb_h);
    gl.ClearColor(0, 0, 0, 1);
    gl.Clear(GL_COLOR_BUFFER_BIT);
    const double scale = std::min(static_cast<double>(fb_w) / frame.width_px,
                                  static_cast<double>(fb_h) / frame.height_px);
    const int w = static_cast<int>(frame.width_px * scale);
    const int h = static_cast<int>(frame.height_px * scale);
    // Rows are top-down and GL's are bottom-up: start at the top, zoom -y.
    gl.WindowPos2i((fb_w - w) / 2, (fb_h - h) / 2 + h);
    gl.PixelZoom(static_cast<GLfloat>(scale), static_cast<GLfloat>(-scale));
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.DrawPixels(frame.width_px, frame.height_px, GL_RGBA, GL_UNSIGNED_BYTE, frame.rgba.data());
  }

  const PreviewOptions options_;
  std::thread thread_;
  LatestSlot<Frame> frames_{Handoff::kOverwrite};  // render loop -> window
  LatestSlot<Frame> spare_{Handoff::kOverwrite};   // window -> render loop, for reuse
  std::atomic<bool> quit_{false};
  std::atomic<bool> closed_{false};
  std::atomic<std::uint64_t> drawn_{0};
};

}  // namespace

std::string preview_unavailable_reason() {
  auto set = [](const char* name) {
    const char* value = std::getenv(name);
    return value != nullptr && *value != '\0';
  };
  if (set("DISPLAY") || set("WAYLAND_DISPLAY")) return {};
  return "no display ($DISPLAY and $WAYLAND_DISPLAY are not set)";
}

Result<std::unique_ptr<Preview>> Preview::open(const PreviewOptions& options) {
  if (const std::string reason = preview_unavailable_reason(); !reason.empty())
    return Error{reason};
  auto preview = std::make_unique<GlfwPreview>(options);
  if (Status started = preview->start(); !started.ok()) return started.error();
  return std::unique_ptr<Preview>(std::move(preview));
}

}  // namespace toonface::daemon
