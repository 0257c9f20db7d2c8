// Headless rendering: an EGL context (no display server), an offscreen framebuffer, the shared
// Renderer, and read-back.
//   HeadlessRenderer r(1280, 720);            // "egl": device route on a GPU, else surfaceless Mesa
//   r.draw(view, camera_preset(CameraPreset::GapCloseUp, view, r.aspect()), options);
//   r.save_png("frame.png");                  // or r.read_rgba(buf) / r.read_rgba_gl(buf) for ffmpeg
// One HeadlessRenderer per thread (its context is current on the thread that created it).
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "render/camera.h"
#include "render/gl_context.h"
#include "render/renderer.h"
#include "render/scene_view.h"

namespace spreadlab::render {

class HeadlessRenderer {
 public:
  // backend: "egl", "egl-surfaceless" or "egl-device" (gl_context.h). samples: MSAA samples
  // (0 = none; llvmpipe supports 4). Throws std::runtime_error if no context can be made.
  HeadlessRenderer(int width, int height, const std::string& backend = "egl", int samples = 0);
  ~HeadlessRenderer();
  HeadlessRenderer(const HeadlessRenderer&) = delete;
  HeadlessRenderer& operator=(const HeadlessRenderer&) = delete;

  void resize(int width, int height);
  void draw(const SceneView& view, const Camera& camera, const RenderOptions& opt = {});
  // Waits for the frame (glFinish); for timing.
  void finish();

  // The last frame as RGBA8, width*height*4 bytes: rows top to bottom (images) ...
  void read_rgba(std::vector<uint8_t>& out);
  // ... or in GL order, bottom to top (what FfmpegPipe with vflip expects; no flip cost).
  void read_rgba_gl(std::vector<uint8_t>& out);
  void save_png(const std::string& path);

  int width() const { return width_; }
  int height() const { return height_; }
  float aspect() const { return float(width_) / float(height_); }
  GlContext& context() { return *ctx_; }
  Renderer& renderer() { return *renderer_; }

 private:
  void create_targets();
  void destroy_targets();
  std::unique_ptr<GlContext> ctx_;
  std::unique_ptr<Renderer> renderer_;
  int width_, height_, samples_;
  unsigned fbo_ = 0, colour_rb_ = 0, depth_rb_ = 0;          // resolve target (read back)
  unsigned ms_fbo_ = 0, ms_colour_rb_ = 0, ms_depth_rb_ = 0;  // multisampled (samples > 0)
  std::vector<uint8_t> scratch_;
};

}  // namespace spreadlab::render
