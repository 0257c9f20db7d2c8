// How the window puts a frame together (dynamic resolution, render_scale.h):
//   1. the 3-D scene into an offscreen colour texture + depth buffer of
//      scaled_pixels(window, scale) (at every scale, 1 included);
//   2. that texture drawn over the whole window, bilinear when stretched;
//   3. the overlay and the UI drawn into the window at full resolution (they stay sharp).
// Why the scene is offscreen even at scale 1: the window then needs no depth buffer
// (BackendOptions::depth_buffer = false), and on llvmpipe a framebuffer without one takes 2-D
// drawing 4-5x faster (measured at 1280x720: a bilinear stretch 1.7 ms against 8.9 ms with a
// depth buffer attached and its test off): the stretch and the UI get cheap, and the copy at
// scale 1 costs about 1 ms.
//   c.begin_scene(w, h, s);   renderer.draw_scene(view, cam, opt, w, h, s);
//   c.show_scene();           renderer.draw_overlay(view, opt, w, h);  ImGui ...;  swap
// Needs a current OpenGL 3.3 context; the offscreen buffers are reallocated only when the
// scaled size changes.
#pragma once

namespace spreadlab::render {

class FrameCompositor {
 public:
  FrameCompositor() = default;
  ~FrameCompositor();  // with the context current
  FrameCompositor(const FrameCompositor&) = delete;
  FrameCompositor& operator=(const FrameCompositor&) = delete;

  // Binds the offscreen framebuffer for the scene of a width x height window at `scale`.
  void begin_scene(int width, int height, float scale);
  // Draws the scene over the window's framebuffer (bound afterwards, full-size viewport).
  void show_scene();
  bool scaled() const { return w_ < width_ || h_ < height_; }  // the last scene was stretched

 private:
  void allocate(int w, int h);
  void release();

  unsigned fbo_ = 0, colour_tex_ = 0, depth_rb_ = 0;
  int w_ = 0, h_ = 0;            // the offscreen size
  int width_ = 0, height_ = 0;   // the window's
  unsigned copy_prog_ = 0, empty_vao_ = 0;  // made on first use
};

}  // namespace spreadlab::render
