// The renderer shared by the window and the headless path: draws a SceneView into the
// framebuffer currently bound, with a current OpenGL 3.3+ core context (gl_context.h).
// Spheres: instanced ray-cast impostors with exact depth; force chains: screen-space wide
// lines, width and colour by normal force; blade/domain boxes, the base cylinders (instanced
// meshes); a colour legend and overlay text (stb_easy_font, no ImGui needed).
// Buffers are reused across frames (grown, never shrunk): no per-frame allocation once warm.
#pragma once
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "render/camera.h"
#include "render/colour_map.h"
#include "render/scene_view.h"
#include "render/text.h"

namespace spreadlab::render {

struct RenderOptions {
  bool light_background = false;                  // projector-friendly near-white background
  Rgb background_dark{0.12f, 0.13f, 0.15f};
  Rgb background_light{0.97f, 0.97f, 0.95f};
  bool show_spheres = true, show_chains = true, show_boxes = true, show_bases = true;
  bool show_legend = true, show_overlay = true;
  float chain_fraction = 1.f;                     // show only the strongest fraction (0..1] of chains
  float chain_width_min_px = 1.f, chain_width_max_px = 6.f;
  bool chains_on_top = true;                      // drawn over the spheres (else depth-tested)
  float cut_y = std::numeric_limits<float>::infinity();  // cut-away: hide spheres with centre y > cut_y
  float radius_scale = 1.f;
  float ambient = 0.38f;
  float outline = 0.55f;                          // silhouette darkening of spheres, 0..1
  float wire_width_px = 1.5f;
  float text_scale = 0.f;                         // 0: from the height (2 at 720 p)
  bool sort_front_to_back = false;                // sort spheres by depth (measured: no gain on llvmpipe)
  bool force_quads = false;                       // draw every sphere as a quad, no point sprites (tests)

  Rgb background() const { return light_background ? background_light : background_dark; }
  bool operator==(const RenderOptions&) const = default;
};

struct FrameStats {
  size_t spheres = 0, quad_spheres = 0, chains_drawn = 0, boxes = 0, cylinders = 0;
  float chain_threshold = 0.f, chain_max = 0.f;  // N
};

class Renderer {
 public:
  Renderer();  // needs a current context; compiles the shaders, creates the buffers
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Draws into the bound framebuffer, viewport (0, 0, width, height); clears it first.
  // = draw_scene at scale 1 + draw_overlay (what the headless path does).
  void draw(const SceneView& view, const Camera& camera, const RenderOptions& opt, int width, int height);
  // The 3-D part (clear, boxes, bases, spheres, wireframes, chains) of a width x height image
  // drawn at `scale` of it: viewport scaled_pixels(width, scale) x scaled_pixels(height, scale)
  // (render_scale.h), the camera's aspect from width/height, line widths in window pixels.
  void draw_scene(const SceneView& view, const Camera& camera, const RenderOptions& opt, int width, int height,
                  float scale = 1.f);
  // The 2-D overlay (text, legend, jam marker) over the bound width x height framebuffer,
  // after draw_scene (it reports the chains drawn); blended, no clear.
  void draw_overlay(const SceneView& view, const RenderOptions& opt, int width, int height);
  const FrameStats& last_stats() const { return stats_; }

 private:
  struct Buffer {
    unsigned id = 0;
    size_t capacity = 0;
  };
  struct MeshInstance { float offset[3], scale[3], colour[3]; };
  struct LineInstance { float a[3], b[3]; uint8_t colour[4]; float width; };

  void upload(Buffer& b, const void* data, size_t bytes);
  void build_lines(const SceneView& v, const RenderOptions& opt, bool chains, float px_scale);
  void build_overlay(const SceneView& v, const RenderOptions& opt, int width, int height);
  void collect_big_spheres(const SphereInstance* s, size_t n, const Mat4f& view, const Mat4f& proj, bool ortho,
                           float radius_scale, float cut_y, int width, int height, float max_px);
  void draw_lines(size_t first, size_t count, const float* viewproj, int width, int height);

  unsigned sphere_prog_ = 0, line_prog_ = 0, mesh_prog_ = 0, overlay_prog_ = 0;
  unsigned sphere_vao_ = 0, line_vao_ = 0, box_vao_ = 0, cyl_vao_ = 0, overlay_vao_ = 0;
  Buffer sphere_buf_, line_buf_, box_mesh_, box_inst_, cyl_mesh_, cyl_inst_, overlay_buf_;
  int box_verts_ = 0, cyl_verts_ = 0;
  unsigned sphere_tex_ = 0, big_tex_ = 0;
  Buffer big_buf_;
  float max_point_size_ = 1.f;
  std::vector<SphereInstance> big_;  // spheres drawn as quads this frame
  int max_texture_buffer_ = 0;

  // Uniform locations.
  struct {
    int view, proj, ortho, radius_scale, cut_y, lut, lut_count, lut_kind, range, depth, light, ambient, outline, spheres, mode, max_point, viewport, unproject, inv_viewport;
  } su_{};
  struct { int view, proj, light, ambient; } mu_{};
  struct { int viewproj, viewport; } lu_{};
  int ou_viewport_ = -1;

  // Per-frame scratch, reused.
  std::vector<SphereInstance> sorted_;
  std::vector<float> sort_keys_;
  std::vector<uint32_t> sort_index_;
  std::vector<float> chain_forces_;
  std::vector<LineInstance> lines_;
  std::vector<MeshInstance> boxes_, cylinders_;
  OverlayBuilder overlay_;
  FrameStats stats_;
  size_t wire_lines_ = 0;  // lines_[0, wire_lines_) are wireframe edges, the rest chains
};

}  // namespace spreadlab::render
