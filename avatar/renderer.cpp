#include "avatar/renderer.hpp"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "avatar/scene.hpp"
#include "avatar/vdfes/scene.hpp"

namespace toonface::avatar {
namespace {

constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec2 a_pos_px;
layout(location = 1) in vec4 a_rgba;
layout(location = 2) in vec3 a_edge_px;
uniform vec2 u_px_to_ndc;
out vec4 v_rgba;
out vec3 v_edge_px;
void main() {
  gl_Position = vec4(a_pos_px.x * u_px_to_ndc.x - 1.0, 1.0 - a_pos_px.y * u_px_to_ndc.y, 0.0, 1.0);
  v_rgba = a_rgba;
  v_edge_px = a_edge_px;
}
)";

constexpr const char* kFragmentShader = R"(#version 330 core
in vec4 v_rgba;
in vec3 v_edge_px;
out vec4 o_rgba;
void main() {
  // Box-filtered coverage of each edge, combined as an intersection.
  vec3 c = clamp(v_edge_px + 0.5, 0.0, 1.0);
  o_rgba = v_rgba * clamp(c.x + c.y + c.z - 2.0, 0.0, 1.0);
}
)";

// The premium rig (avatar/vdfes/scene.hpp): depth-tested toon-shaded fills
// (three bands of a light fixed in camera space, Lake et al. 2000) and ink
// ribbons whose coverage falls off across their last pixel.
constexpr const char* kPremiumVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_pos;  // x_px, y_px, depth
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_ink;  // across_px, half_px
layout(location = 3) in vec4 a_rgba;
uniform vec2 u_px_to_ndc;
out vec3 v_normal;
out vec2 v_ink;
out vec4 v_rgba;
void main() {
  gl_Position = vec4(a_pos.x * u_px_to_ndc.x - 1.0, 1.0 - a_pos.y * u_px_to_ndc.y, a_pos.z, 1.0);
  v_normal = a_normal;
  v_ink = a_ink;
  v_rgba = a_rgba;
}
)";

constexpr const char* kPremiumFragmentShader = R"(#version 330 core
in vec3 v_normal;
in vec2 v_ink;
in vec4 v_rgba;
out vec4 o_rgba;
const vec3 kLight = vec3(-0.3432, 0.4412, 0.8294);  // normalised (-0.35, 0.45, 0.82)
void main() {
  if (v_ink.y > 0.0) {
    float a = clamp(v_ink.y - abs(v_ink.x) + 0.5, 0.0, 1.0);
    o_rgba = vec4(v_rgba.rgb * a, a);  // premultiplied
    return;
  }
  float d = dot(normalize(v_normal), kLight);
  float k = d > 0.55 ? 1.0 : (d > 0.15 ? 0.86 : 0.72);
  o_rgba = vec4(v_rgba.rgb * k, 1.0);
}
)";

Result<GLuint> compile(GLenum type, const char* source) {
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok == GL_TRUE) return shader;
  char log[1024] = {};
  glGetShaderInfoLog(shader, sizeof(log), nullptr, log);
  glDeleteShader(shader);
  return Error{std::string("OSMesa: shader does not compile: ") + log};
}

Result<GLuint> link(const char* vertex, const char* fragment) {
  auto vs = compile(GL_VERTEX_SHADER, vertex);
  if (!vs) return vs.error();
  auto fs = compile(GL_FRAGMENT_SHADER, fragment);
  if (!fs) return fs.error();
  const GLuint program = glCreateProgram();
  glAttachShader(program, *vs);
  glAttachShader(program, *fs);
  glLinkProgram(program);
  glDeleteShader(*vs);
  glDeleteShader(*fs);
  GLint linked = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &linked);
  if (linked != GL_TRUE) return Error{"OSMesa: shader program does not link"};
  return program;
}

// A 2.5D rig's scene or a premium rig's.
using AnyScene = std::variant<SceneBuilder, vdfes::PremiumScene>;

AnyScene scene_for(Rig rig, const RenderSettings& settings) {
  if (rig.premium) {
    const FrameLayout layout = layout_for(settings.width_px, settings.height_px);
    // Ink 2 px wide at a 480 px frame height, in proportion elsewhere.
    const double ink_px = std::max(1.0, 2.0 * settings.height_px / 480.0);
    std::array<std::uint8_t, 4> ink{};
    for (std::size_t k = 0; k < 3; ++k)
      ink[k] = static_cast<std::uint8_t>(std::clamp(settings.ink_rgb[k], 0, 255));
    ink[3] = 255;
    return vdfes::PremiumScene(
        rig.premium, {layout.px_per_unit, layout.centre_x_px, layout.centre_y_px}, ink_px, ink);
  }
  return SceneBuilder(std::move(rig), settings.width_px, settings.height_px, settings.antialias);
}

class GlRenderer final : public Renderer {
 public:
  GlRenderer(const RenderSettings& settings, OSMesaContext context, Rig rig)
      : settings_(settings),
        context_(context),
        scene_(scene_for(std::move(rig), settings)),
        pixels_(static_cast<std::size_t>(settings.width_px) * settings.height_px * 4) {}

  ~GlRenderer() override {
    if (make_current()) {
      glDeleteBuffers(1, &vbo_);
      glDeleteVertexArrays(1, &vao_);
      glDeleteProgram(program_);
      glDeleteBuffers(1, &premium_vbo_);
      glDeleteVertexArrays(1, &premium_vao_);
      glDeleteProgram(premium_program_);
    }
    OSMesaDestroyContext(context_);
  }

  Status init() {
    if (!make_current()) return Error{"OSMesa: OSMesaMakeCurrent failed"};
    // Rows top-down in our buffer, as ImageView wants, without a CPU flip.
    OSMesaPixelStore(OSMESA_Y_UP, 0);
    const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    gl_renderer_ = renderer != nullptr ? renderer : "";
    spdlog::info("avatar: GL_RENDERER = {}", gl_renderer_);
    if (gl_renderer_.find("softpipe") != std::string::npos) {
      return Error{"OSMesa: the driver is softpipe (" + gl_renderer_ +
                   "), too slow for live rendering; llvmpipe is needed (unset GALLIUM_DRIVER "
                   "or set it to llvmpipe)"};
    }
    auto program = link(kVertexShader, kFragmentShader);
    if (!program) return program.error();
    program_ = *program;
    glUseProgram(program_);
    glUniform2f(glGetUniformLocation(program_, "u_px_to_ndc"), 2.0f / settings_.width_px,
                2.0f / settings_.height_px);
    glGenVertexArrays(1, &vao_);
    glBindVertexArray(vao_);
    glGenBuffers(1, &vbo_);
    glBindBuffer(GL_ARRAY_BUFFER, vbo_);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                          reinterpret_cast<const void*>(offsetof(Vertex, x_px)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(Vertex),
                          reinterpret_cast<const void*>(offsetof(Vertex, rgba)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                          reinterpret_cast<const void*>(offsetof(Vertex, edge_px)));

    auto premium = link(kPremiumVertexShader, kPremiumFragmentShader);
    if (!premium) return premium.error();
    premium_program_ = *premium;
    glUseProgram(premium_program_);
    glUniform2f(glGetUniformLocation(premium_program_, "u_px_to_ndc"), 2.0f / settings_.width_px,
                2.0f / settings_.height_px);
    glGenVertexArrays(1, &premium_vao_);
    glBindVertexArray(premium_vao_);
    glGenBuffers(1, &premium_vbo_);
    glBindBuffer(GL_ARRAY_BUFFER, premium_vbo_);
    using vdfes::PremiumVertex;
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(PremiumVertex),
                          reinterpret_cast<const void*>(offsetof(PremiumVertex, x_px)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(PremiumVertex),
                          reinterpret_cast<const void*>(offsetof(PremiumVertex, nx)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, sizeof(PremiumVertex),
                          reinterpret_cast<const void*>(offsetof(PremiumVertex, across_px)));
    glEnableVertexAttribArray(3);
    glVertexAttribPointer(3, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(PremiumVertex),
                          reinterpret_cast<const void*>(offsetof(PremiumVertex, rgba)));

    glViewport(0, 0, settings_.width_px, settings_.height_px);
    glDisable(GL_DEPTH_TEST);
    glEnable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);  // colours are premultiplied
    const auto& bg = settings_.background_rgba;
    const float alpha = bg[3] / 255.0f;
    glClearColor(bg[0] / 255.0f * alpha, bg[1] / 255.0f * alpha, bg[2] / 255.0f * alpha, alpha);
    const GLenum error = glGetError();
    if (error != GL_NO_ERROR)
      return Error{"OSMesa: GL error " + std::to_string(error) + " in setup"};
    return Status::success();
  }

  ImageView render(const RigParams& params) override {
    TOONFACE_CHECK(make_current(), "OSMesaMakeCurrent failed on an initialised context");
    if (fading_from_ && fade_left_ > 0) {
      // The old rig's picture, then the new one's, mixed on the CPU: a
      // whole-picture fade (drawing the new rig translucent over the old
      // would show its own parts through each other).
      draw(*fading_from_, params);
      faded_.assign(pixels_.begin(), pixels_.end());
      draw(scene_, params);
      const int new_weight = 256 * (fade_total_ - fade_left_ + 1) / (fade_total_ + 1);
      for (std::size_t i = 0; i < pixels_.size(); ++i)
        pixels_[i] = static_cast<std::uint8_t>(
            (pixels_[i] * new_weight + faded_[i] * (256 - new_weight) + 128) >> 8);
      if (--fade_left_ == 0) fading_from_.reset();
    } else {
      draw(scene_, params);
    }
    return ImageView{pixels_.data(), settings_.width_px, settings_.height_px,
                     settings_.width_px * 4, PixelFormat::kRgba32};
  }

  void replace_rig(Rig rig, int fade_frames) override {
    TOONFACE_CHECK(fade_frames >= 0, "fade_frames must not be negative");
    AnyScene next = scene_for(std::move(rig), settings_);
    if (fade_frames > 0) fading_from_.emplace(std::move(scene_));
    scene_ = std::move(next);
    fade_total_ = fade_left_ = fade_frames;
  }

  const std::string& gl_renderer() const override { return gl_renderer_; }
  std::size_t last_triangle_count() const override { return triangles_; }

 private:
  bool make_current() {
    if (OSMesaGetCurrentContext() == context_) return true;
    return OSMesaMakeCurrent(context_, pixels_.data(), GL_UNSIGNED_BYTE, settings_.width_px,
                             settings_.height_px) == GL_TRUE;
  }

  // One scene into pixels_, straight alpha.
  void draw(AnyScene& scene, const RigParams& params) {
    if (auto* flat = std::get_if<SceneBuilder>(&scene)) {
      const std::span<const Vertex> vertices = flat->build(params);
      triangles_ = vertices.size() / 3;
      glClear(GL_COLOR_BUFFER_BIT);
      glUseProgram(program_);
      glBindVertexArray(vao_);
      glBindBuffer(GL_ARRAY_BUFFER, vbo_);
      // Orphaning the buffer each frame avoids waiting on the previous draw.
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size_bytes()), vertices.data(),
                   GL_STREAM_DRAW);
      glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(vertices.size()));
    } else {
      const vdfes::PremiumFrame frame = std::get<vdfes::PremiumScene>(scene).build(params);
      triangles_ = frame.vertices.size() / 3;
      glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
      glUseProgram(premium_program_);
      glBindVertexArray(premium_vao_);
      glBindBuffer(GL_ARRAY_BUFFER, premium_vbo_);
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(frame.vertices.size_bytes()),
                   frame.vertices.data(), GL_STREAM_DRAW);
      glEnable(GL_DEPTH_TEST);
      glDepthFunc(GL_LESS);
      glDepthMask(GL_TRUE);
      glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(frame.fill_vertices));
      // The ink over the fills it outlines, hidden by what is in front.
      glDepthFunc(GL_LEQUAL);
      glDepthMask(GL_FALSE);
      glDrawArrays(GL_TRIANGLES, static_cast<GLint>(frame.fill_vertices),
                   static_cast<GLsizei>(frame.vertices.size() - frame.fill_vertices));
      glDepthMask(GL_TRUE);
      glDisable(GL_DEPTH_TEST);
    }
    glFinish();  // OSMesa copies the frame into pixels_ here
    if (settings_.background_rgba[3] < 255) unpremultiply();
  }

  // The view promises straight alpha; blending produced premultiplied.
  void unpremultiply() {
    for (std::size_t i = 0; i < pixels_.size(); i += 4) {
      const unsigned a = pixels_[i + 3];
      if (a == 0 || a == 255) continue;
      for (int c = 0; c < 3; ++c) {
        pixels_[i + c] =
            static_cast<std::uint8_t>(std::min(255u, (pixels_[i + c] * 255u + a / 2) / a));
      }
    }
  }

  RenderSettings settings_;
  OSMesaContext context_;
  AnyScene scene_;
  // While a replaced rig fades out (replace_rig): its scene, the renders
  // left, and its picture of the current frame.
  std::optional<AnyScene> fading_from_;
  int fade_total_ = 0;
  int fade_left_ = 0;
  std::vector<std::uint8_t> faded_;
  std::vector<std::uint8_t> pixels_;
  std::string gl_renderer_;
  GLuint program_ = 0;
  GLuint vao_ = 0;
  GLuint vbo_ = 0;
  GLuint premium_program_ = 0;
  GLuint premium_vao_ = 0;
  GLuint premium_vbo_ = 0;
  std::size_t triangles_ = 0;
};

}  // namespace

Result<std::unique_ptr<Renderer>> Renderer::create(const RenderSettings& settings) {
  auto rig = load_rig(settings.rig_path.empty() ? builtin_rig_path("kid") : settings.rig_path);
  if (!rig.ok()) return rig.error();
  return create(settings, std::move(rig).value());
}

Result<std::unique_ptr<Renderer>> Renderer::create(const RenderSettings& settings, Rig rig) {
  if (settings.width_px < 16 || settings.width_px > 1920 || settings.height_px < 16 ||
      settings.height_px > 1080) {
    return Error{"renderer: size " + std::to_string(settings.width_px) + "x" +
                 std::to_string(settings.height_px) + " is outside 16x16..1920x1080"};
  }
  for (int channel : settings.background_rgba) {
    if (channel < 0 || channel > 255) {
      return Error{"renderer: background channel " + std::to_string(channel) +
                   " is outside 0..255"};
    }
  }
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,  // the premium rig's depth test
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_ACCUM_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  OSMesaContext context = OSMesaCreateContextAttribs(attribs, nullptr);
  if (context == nullptr) return Error{"OSMesa: cannot create a GL 3.3 core context"};
  auto renderer = std::make_unique<GlRenderer>(settings, context, std::move(rig));
  if (Status status = renderer->init(); !status) return status.error();
  return std::unique_ptr<Renderer>(std::move(renderer));
}

}  // namespace toonface::avatar
