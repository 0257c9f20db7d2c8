#include "render/renderer.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <functional>
#include <numeric>
#include <stdexcept>

#include "render/render_scale.h"
#include "render/shaders.h"

namespace spreadlab::render {
namespace {

static_assert(sizeof(SphereInstance) == 24, "SphereInstance is uploaded as is: 3+1+1 floats + uint32");
static_assert(offsetof(SphereInstance, radius) == 12 && offsetof(SphereInstance, value) == 16 &&
              offsetof(SphereInstance, clump) == 20);

constexpr float kLight[3] = {-0.36f, 0.56f, 0.75f};  // view space, normalised below

const void* off(size_t n) { return reinterpret_cast<const void*>(n); }

std::vector<float> cube_mesh() {  // unit cube 0..1, 36 vertices: position, normal
  std::vector<float> v;
  auto face = [&](int axis, float side) {
    const int u = (axis + 1) % 3, w = (axis + 2) % 3;
    float n[3] = {0, 0, 0};
    n[axis] = side > 0.5f ? 1.f : -1.f;
    const float uv[6][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}};
    for (auto& q : uv) {
      float p[3];
      p[axis] = side;
      p[u] = q[0];
      p[w] = q[1];
      v.insert(v.end(), {p[0], p[1], p[2], n[0], n[1], n[2]});
    }
  };
  for (int a = 0; a < 3; ++a) {
    face(a, 0.f);
    face(a, 1.f);
  }
  return v;
}

std::vector<float> cylinder_mesh(int segments) {  // axis y in [0,1], radius 1 in x-z
  std::vector<float> v;
  const float two_pi = 6.2831853f;
  for (int i = 0; i < segments; ++i) {
    const float a0 = two_pi * float(i) / float(segments), a1 = two_pi * float(i + 1) / float(segments);
    const float x0 = std::cos(a0), z0 = std::sin(a0), x1 = std::cos(a1), z1 = std::sin(a1);
    // side
    v.insert(v.end(), {x0, 0, z0, x0, 0, z0, x1, 0, z1, x1, 0, z1, x1, 1, z1, x1, 0, z1});
    v.insert(v.end(), {x0, 0, z0, x0, 0, z0, x1, 1, z1, x1, 0, z1, x0, 1, z0, x0, 0, z0});
    // caps
    v.insert(v.end(), {0, 0, 0, 0, -1, 0, x0, 0, z0, 0, -1, 0, x1, 0, z1, 0, -1, 0});
    v.insert(v.end(), {0, 1, 0, 0, 1, 0, x1, 1, z1, 0, 1, 0, x0, 1, z0, 0, 1, 0});
  }
  return v;
}

Rgba8 to_rgba8(const Rgb& c, float alpha = 1.f) {
  auto q = [](float x) { return uint8_t(std::lround(std::clamp(x, 0.f, 1.f) * 255.f)); };
  return {q(c[0]), q(c[1]), q(c[2]), q(alpha)};
}

void check_gl_error(const char* while_doing) {
  const GLenum err = glGetError();
  if (err == GL_NO_ERROR) return;
  char buf[96];
  std::snprintf(buf, sizeof buf, "OpenGL error 0x%x while %s", unsigned(err), while_doing);
  throw std::runtime_error(buf);
}

std::string fmt(const char* f, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

}  // namespace

Renderer::Renderer() {
  sphere_prog_ = link_program("sphere.vert.glsl", "sphere.frag.glsl");
  line_prog_ = link_program("line.vert.glsl", "flat.frag.glsl");
  mesh_prog_ = link_program("mesh.vert.glsl", "mesh.frag.glsl");
  overlay_prog_ = link_program("overlay.vert.glsl", "flat.frag.glsl");

  auto loc = [](unsigned p, const char* n) { return glGetUniformLocation(p, n); };
  su_ = {loc(sphere_prog_, "u_view"),  loc(sphere_prog_, "u_proj"),      loc(sphere_prog_, "u_ortho"),
         loc(sphere_prog_, "u_radius_scale"), loc(sphere_prog_, "u_cut_y"), loc(sphere_prog_, "u_lut"),
         loc(sphere_prog_, "u_lut_count"), loc(sphere_prog_, "u_lut_kind"), loc(sphere_prog_, "u_range"),
         loc(sphere_prog_, "u_depth"), loc(sphere_prog_, "u_light"),   loc(sphere_prog_, "u_ambient"),
         loc(sphere_prog_, "u_outline"), -1, -1, -1, -1, -1, -1};
  mu_ = {loc(mesh_prog_, "u_view"), loc(mesh_prog_, "u_proj"), loc(mesh_prog_, "u_light"), loc(mesh_prog_, "u_ambient")};
  lu_ = {loc(line_prog_, "u_viewproj"), loc(line_prog_, "u_viewport")};
  ou_viewport_ = loc(overlay_prog_, "u_viewport");

  unsigned vaos[5];
  glGenVertexArrays(5, vaos);
  sphere_vao_ = vaos[0], line_vao_ = vaos[1], box_vao_ = vaos[2], cyl_vao_ = vaos[3], overlay_vao_ = vaos[4];
  for (Buffer* b : {&sphere_buf_, &big_buf_, &line_buf_, &box_mesh_, &box_inst_, &cyl_mesh_, &cyl_inst_, &overlay_buf_})
    glGenBuffers(1, &b->id);

  // Spheres: a buffer texture (RG32F, 3 texels per sphere) over the SphereInstance array.
  glBindVertexArray(sphere_vao_);
  glBindBuffer(GL_TEXTURE_BUFFER, sphere_buf_.id);
  glBufferData(GL_TEXTURE_BUFFER, sizeof(SphereInstance), nullptr, GL_STREAM_DRAW);
  sphere_buf_.capacity = sizeof(SphereInstance);
  glGenTextures(1, &sphere_tex_);
  glBindTexture(GL_TEXTURE_BUFFER, sphere_tex_);
  glTexBuffer(GL_TEXTURE_BUFFER, GL_RG32F, sphere_buf_.id);
  glBindTexture(GL_TEXTURE_BUFFER, 0);
  glBindBuffer(GL_TEXTURE_BUFFER, big_buf_.id);
  glBufferData(GL_TEXTURE_BUFFER, sizeof(SphereInstance), nullptr, GL_STREAM_DRAW);
  big_buf_.capacity = sizeof(SphereInstance);
  glGenTextures(1, &big_tex_);
  glBindTexture(GL_TEXTURE_BUFFER, big_tex_);
  glTexBuffer(GL_TEXTURE_BUFFER, GL_RG32F, big_buf_.id);
  glBindTexture(GL_TEXTURE_BUFFER, 0);
  glBindBuffer(GL_TEXTURE_BUFFER, 0);
  glGetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &max_texture_buffer_);
  {
    float range[2] = {1.f, 1.f};
    glGetFloatv(GL_POINT_SIZE_RANGE, range);
    max_point_size_ = std::min(range[1], 1024.f);
  }
  su_.spheres = loc(sphere_prog_, "u_spheres");
  su_.mode = loc(sphere_prog_, "u_mode");
  su_.max_point = loc(sphere_prog_, "u_max_point");
  su_.viewport = loc(sphere_prog_, "u_viewport");
  su_.unproject = loc(sphere_prog_, "u_unproject");
  su_.inv_viewport = loc(sphere_prog_, "u_inv_viewport");

  // Lines.
  glBindVertexArray(line_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, line_buf_.id);
  const GLsizei ls = sizeof(LineInstance);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, ls, off(offsetof(LineInstance, a)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, ls, off(offsetof(LineInstance, b)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, ls, off(offsetof(LineInstance, colour)));
  glEnableVertexAttribArray(3);
  glVertexAttribPointer(3, 1, GL_FLOAT, GL_FALSE, ls, off(offsetof(LineInstance, width)));
  for (int i = 0; i < 4; ++i) glVertexAttribDivisor(GLuint(i), 1);

  // Meshes: static unit mesh + per-instance offset/scale/colour.
  auto setup_mesh = [&](unsigned vao, Buffer& mesh, Buffer& inst, const std::vector<float>& verts, int& count) {
    glBindVertexArray(vao);
    glBindBuffer(GL_ARRAY_BUFFER, mesh.id);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(verts.size() * sizeof(float)), verts.data(), GL_STATIC_DRAW);
    mesh.capacity = verts.size() * sizeof(float);
    count = int(verts.size() / 6);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), off(0));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), off(3 * sizeof(float)));
    glBindBuffer(GL_ARRAY_BUFFER, inst.id);
    const GLsizei is = sizeof(MeshInstance);
    for (int i = 0; i < 3; ++i) {
      glEnableVertexAttribArray(GLuint(2 + i));
      glVertexAttribPointer(GLuint(2 + i), 3, GL_FLOAT, GL_FALSE, is, off(size_t(i) * 3 * sizeof(float)));
      glVertexAttribDivisor(GLuint(2 + i), 1);
    }
  };
  setup_mesh(box_vao_, box_mesh_, box_inst_, cube_mesh(), box_verts_);
  setup_mesh(cyl_vao_, cyl_mesh_, cyl_inst_, cylinder_mesh(24), cyl_verts_);

  // Overlay.
  glBindVertexArray(overlay_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, overlay_buf_.id);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(OverlayVertex), off(offsetof(OverlayVertex, x)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(OverlayVertex), off(offsetof(OverlayVertex, colour)));
  glBindVertexArray(0);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  if (glGetError() != GL_NO_ERROR) throw std::runtime_error("OpenGL error while creating the renderer");
}

Renderer::~Renderer() {
  unsigned vaos[5] = {sphere_vao_, line_vao_, box_vao_, cyl_vao_, overlay_vao_};
  glDeleteVertexArrays(5, vaos);
  glDeleteTextures(1, &sphere_tex_);
  glDeleteTextures(1, &big_tex_);
  for (Buffer* b : {&sphere_buf_, &big_buf_, &line_buf_, &box_mesh_, &box_inst_, &cyl_mesh_, &cyl_inst_, &overlay_buf_})
    glDeleteBuffers(1, &b->id);
  for (unsigned p : {sphere_prog_, line_prog_, mesh_prog_, overlay_prog_}) glDeleteProgram(p);
}

namespace {
// Bounds of x/(-z) of a sphere seen from the origin (as in sphere.vert.glsl).
void axis_bounds(float a, float z, float r, float& lo, float& hi) {
  const float l2 = a * a + z * z, t = std::sqrt(std::max(l2 - r * r, 0.f)), inv = 1.f / l2;
  const float cs = t * t * inv, sn = t * r * inv;
  const float v1x = cs * a - sn * z, v1y = sn * a + cs * z, v2x = cs * a + sn * z, v2y = -sn * a + cs * z;
  const float b1 = v1x / -v1y, b2 = v2x / -v2y;
  lo = std::min(b1, b2);
  hi = std::max(b1, b2);
}
}  // namespace

void Renderer::collect_big_spheres(const SphereInstance* s, size_t n, const Mat4f& V, const Mat4f& P, bool ortho,
                                   float radius_scale, float cut_y, int width, int height, float max_px) {
  big_.clear();
  const float near_z = -P[14] / (P[10] - 1.f);
  const float hw = 0.5f * float(width), hh = 0.5f * float(height);
  const float edge = 0.999f;
  for (size_t i = 0; i < n; ++i) {
    const SphereInstance& sp = s[i];
    if (sp.centre[1] > cut_y) continue;
    const float r = sp.radius * radius_scale;
    if (!(r > 0.f)) continue;
    const float x = sp.centre[0], y = sp.centre[1], z = sp.centre[2];
    const float cx = V[0] * x + V[4] * y + V[8] * z + V[12];
    const float cy = V[1] * x + V[5] * y + V[9] * z + V[13];
    const float cz = V[2] * x + V[6] * y + V[10] * z + V[14];
    float lx, hx, ly, hy;
    if (ortho) {
      lx = P[0] * (cx - r) + P[12], hx = P[0] * (cx + r) + P[12];
      ly = P[5] * (cy - r) + P[13], hy = P[5] * (cy + r) + P[13];
    } else {
      if (cz + r > near_z) continue;  // culled by the shader
      axis_bounds(cx, cz, r, lx, hx);
      axis_bounds(cy, cz, r, ly, hy);
      lx *= P[0], hx *= P[0], ly *= P[5], hy *= P[5];
    }
    if (hx < -1.f || lx > 1.f || hy < -1.f || ly > 1.f) continue;  // off-screen
    const float mx = 0.5f * (lx + hx), my = 0.5f * (ly + hy);
    const float size = std::max((hx - lx) * hw, (hy - ly) * hh) + 1.f;
    if (size > max_px || std::fabs(mx) > edge || std::fabs(my) > edge) big_.push_back(sp);
  }
}

void Renderer::upload(Buffer& b, const void* data, size_t bytes) {
  glBindBuffer(GL_ARRAY_BUFFER, b.id);
  if (bytes > b.capacity) {
    b.capacity = std::max(bytes, b.capacity * 2);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(b.capacity), nullptr, GL_STREAM_DRAW);
  }
  // No orphaning (glBufferData(nullptr) every frame): on llvmpipe that is a fresh allocation
  // per frame, whose page faults cost more than the wait for the previous frame.
  if (bytes) glBufferSubData(GL_ARRAY_BUFFER, 0, GLsizeiptr(bytes), data);
}

void Renderer::build_lines(const SceneView& v, const RenderOptions& opt, bool chains, float px_scale) {
  lines_.clear();
  // Widths are window pixels; a scaled scene is stretched afterwards, so draw them narrower
  // (but at least 1 px, or thin lines break up).
  auto px = [&](float window_px) { return std::max(1.f, window_px * px_scale); };
  // Wireframe boxes: 12 edges each.
  for (const Box& b : v.boxes) {
    if (!b.wireframe) continue;
    const Rgba8 c = to_rgba8(b.colour);
    const float x[2] = {b.lo[0], b.hi[0]}, y[2] = {b.lo[1], b.hi[1]}, z[2] = {b.lo[2], b.hi[2]};
    auto edge = [&](float ax, float ay, float az, float bx, float by, float bz) {
      lines_.push_back({{ax, ay, az}, {bx, by, bz}, {c[0], c[1], c[2], c[3]}, px(opt.wire_width_px)});
    };
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) {
        edge(x[0], y[i], z[j], x[1], y[i], z[j]);
        edge(x[i], y[0], z[j], x[i], y[1], z[j]);
        edge(x[i], y[j], z[0], x[i], y[j], z[1]);
      }
  }
  wire_lines_ = lines_.size();
  stats_.chains_drawn = 0;
  stats_.chain_threshold = stats_.chain_max = 0.f;
  if (!chains || v.chains.empty()) return;
  // Threshold: keep the strongest fraction.
  chain_forces_.resize(v.chains.size());
  float fmax = 0.f;
  for (size_t i = 0; i < v.chains.size(); ++i) {
    chain_forces_[i] = std::fabs(v.chains[i].force);
    fmax = std::max(fmax, chain_forces_[i]);
  }
  float threshold = 0.f;
  const float frac = std::clamp(opt.chain_fraction, 0.f, 1.f);
  if (frac < 1.f) {
    const size_t keep = size_t(std::ceil(double(frac) * double(v.chains.size())));
    if (keep == 0) return;
    auto kth = chain_forces_.begin() + std::ptrdiff_t(keep - 1);
    std::nth_element(chain_forces_.begin(), kth, chain_forces_.end(), std::greater<float>());
    threshold = *kth;
  }
  if (!(fmax > 0.f)) fmax = 1.f;
  for (const ForceChain& ch : v.chains) {
    const float f = std::fabs(ch.force);
    if (f < threshold) continue;
    const float t = std::clamp(f / fmax, 0.f, 1.f);
    const Rgba8 c = to_rgba8(force_colour(t));
    const float w = px(opt.chain_width_min_px + (opt.chain_width_max_px - opt.chain_width_min_px) * t);
    lines_.push_back({{ch.a[0], ch.a[1], ch.a[2]}, {ch.b[0], ch.b[1], ch.b[2]}, {c[0], c[1], c[2], c[3]}, w});
  }
  stats_.chains_drawn = lines_.size() - wire_lines_;
  stats_.chain_threshold = threshold;
  stats_.chain_max = fmax;
}

void Renderer::build_overlay(const SceneView& v, const RenderOptions& opt, int width, int height) {
  overlay_.clear();
  const float s = opt.text_scale > 0.f ? opt.text_scale : std::max(1.f, std::round(float(height) / 360.f));
  const bool light = opt.light_background;
  const Rgba8 ink = light ? Rgba8{20, 20, 25, 255} : Rgba8{235, 235, 240, 255};
  const Rgba8 panel = light ? Rgba8{255, 255, 255, 190} : Rgba8{0, 0, 0, 140};
  const float pad = 4.f * s, line_h = 10.f * s;

  if (opt.show_overlay) {
    std::vector<std::string> lines = v.overlay;  // small; text only
    if (stats_.chains_drawn > 0) {
      std::string l = "force chains: " + std::to_string(stats_.chains_drawn);
      if (opt.chain_fraction < 1.f) l += " (strongest " + fmt("%.0f", 100.0 * opt.chain_fraction) + "%)";
      l += ", max " + fmt("%.3g", stats_.chain_max) + " N";
      lines.push_back(l);
    }
    if (!lines.empty()) {
      float w = 0.f;
      for (const auto& l : lines) w = std::max(w, OverlayBuilder::text_width(l, s));
      overlay_.rect(pad, pad, w + 2 * pad, line_h * float(lines.size()) + pad, panel);
      for (size_t i = 0; i < lines.size(); ++i) overlay_.text(2 * pad, 2 * pad + line_h * float(i), lines[i], ink, s);
    }
    if (v.jam_marker) {
      const std::string t = "JAM";
      const float tw = OverlayBuilder::text_width(t, 2 * s);
      const float x = 0.5f * (float(width) - tw) - 2 * pad;
      overlay_.rect(x, pad, tw + 4 * pad, 20.f * s, {200, 20, 20, 235});
      overlay_.text(x + 2 * pad, pad + 3.f * s, t, {255, 255, 255, 255}, 2 * s);
    }
  }

  if (opt.show_legend && opt.show_spheres && !v.spheres.empty()) {
    const ColourLut lut = make_lut(v.colour_mode);
    const std::string title = v.legend_title.empty() ? colour_mode_name(v.colour_mode) : v.legend_title;
    std::vector<std::pair<std::string, Rgb>> swatches;
    bool bar = false;
    if (lut.kind == 0) {
      int max_class = 0;
      for (const auto& sp : v.spheres) max_class = std::max(max_class, int(std::floor(sp.value + 0.5f)));
      max_class = std::min(max_class, lut.count - 1);
      for (int k = 0; k <= max_class; ++k) {
        const std::string name = size_t(k) < v.class_labels.size() ? v.class_labels[size_t(k)] : "class " + std::to_string(k);
        swatches.push_back({name, lut.colours[size_t(k)]});
      }
    } else if (lut.kind == 3) {
      swatches.push_back({"in a jam", lut.colours[1]});
      swatches.push_back({"free", lut.colours[0]});
    } else if (lut.kind == 1) {
      bar = true;
    }
    const std::string hi = fmt("%.3g", v.value_max), lo = fmt("%.3g", v.value_min);
    float w = OverlayBuilder::text_width(title, s);
    for (auto& sw : swatches) w = std::max(w, 12.f * s + OverlayBuilder::text_width(sw.first, s));
    if (bar) w = std::max(w, 14.f * s + std::max(OverlayBuilder::text_width(hi, s), OverlayBuilder::text_width(lo, s)));
    const float bar_h = std::max(40.f, 0.3f * float(height));
    const float h = line_h + (bar ? bar_h + line_h * 0.5f : line_h * float(swatches.size()));
    const float x0 = float(width) - w - 3 * pad, y0 = pad;
    overlay_.rect(x0, y0, w + 2 * pad, h + 2 * pad, panel);
    overlay_.text(x0 + pad, y0 + pad, title, ink, s);
    float y = y0 + pad + line_h;
    if (bar) {
      const int n = 32;
      for (int i = 0; i < n; ++i) {  // top = value_max
        const float t = 1.f - (float(i) + 0.5f) / float(n);
        const float val = v.value_min + t * (v.value_max - v.value_min);
        const Rgb c = sphere_colour(lut, val, 0, v.value_min, v.value_max);
        overlay_.rect(x0 + pad, y + bar_h * float(i) / float(n), 8.f * s, bar_h / float(n) + 0.5f, to_rgba8(c));
      }
      overlay_.text(x0 + pad + 11.f * s, y, hi, ink, s);
      overlay_.text(x0 + pad + 11.f * s, y + bar_h - 7.f * s, lo, ink, s);
    } else {
      for (auto& sw : swatches) {
        overlay_.rect(x0 + pad, y, 8.f * s, 7.f * s, to_rgba8(sw.second));
        overlay_.text(x0 + pad + 11.f * s, y, sw.first, ink, s);
        y += line_h;
      }
    }
  }
}

void Renderer::draw_lines(size_t first, size_t count, const float* viewproj, int width, int height) {
  if (count == 0) return;
  glUseProgram(line_prog_);
  glUniformMatrix4fv(lu_.viewproj, 1, GL_FALSE, viewproj);
  glUniform2f(lu_.viewport, float(width), float(height));
  glBindVertexArray(line_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, line_buf_.id);
  // Point the per-instance attributes at the wanted sub-range.
  const size_t base = first * sizeof(LineInstance);
  const GLsizei ls = sizeof(LineInstance);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, ls, off(base + offsetof(LineInstance, a)));
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, ls, off(base + offsetof(LineInstance, b)));
  glVertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, ls, off(base + offsetof(LineInstance, colour)));
  glVertexAttribPointer(3, 1, GL_FLOAT, GL_FALSE, ls, off(base + offsetof(LineInstance, width)));
  glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, GLsizei(count));
}

void Renderer::draw(const SceneView& v, const Camera& cam, const RenderOptions& opt, int width, int height) {
  draw_scene(v, cam, opt, width, height, 1.f);
  draw_overlay(v, opt, width, height);
}

void Renderer::draw_scene(const SceneView& v, const Camera& cam, const RenderOptions& opt, int full_width,
                          int full_height, float scale) {
  stats_ = {};
  // Everything below works in the pixels of the target; only the aspect is the window's (the
  // rounded target size would distort it slightly once stretched back).
  const int width = scaled_pixels(full_width, scale), height = scaled_pixels(full_height, scale);
  glViewport(0, 0, width, height);
  const Rgb bg = opt.background();
  glClearColor(bg[0], bg[1], bg[2], 1.f);
  glClearDepth(1.0);
  glDepthMask(GL_TRUE);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);

  const float aspect = float(full_width) / float(std::max(full_height, 1));
  const Mat4f view = cam.view_matrix(), proj = cam.projection_matrix(aspect);
  Mat4f viewproj{};
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) {
      float s = 0.f;
      for (int k = 0; k < 4; ++k) s += proj[size_t(k * 4 + r)] * view[size_t(c * 4 + k)];
      viewproj[size_t(c * 4 + r)] = s;
    }
  const float ln = std::sqrt(kLight[0] * kLight[0] + kLight[1] * kLight[1] + kLight[2] * kLight[2]);
  const float light[3] = {kLight[0] / ln, kLight[1] / ln, kLight[2] / ln};

  // Solid boxes (blade) and the base cylinders.
  if (opt.show_boxes || opt.show_bases) {
    boxes_.clear();
    cylinders_.clear();
    if (opt.show_boxes)
      for (const Box& b : v.boxes)
        if (!b.wireframe)
          boxes_.push_back({{b.lo[0], b.lo[1], b.lo[2]},
                            {b.hi[0] - b.lo[0], b.hi[1] - b.lo[1], b.hi[2] - b.lo[2]},
                            {b.colour[0], b.colour[1], b.colour[2]}});
    if (opt.show_bases)
      for (const CylinderRow& r : v.bases) {
        if (!(r.pitch > 0.f)) continue;
        const long n = std::lround(std::floor((r.x1 - r.x0) / r.pitch + 1e-3f)) + 1;
        for (long k = 0; k < n && k < 1000000; ++k)
          cylinders_.push_back({{r.x0 + float(k) * r.pitch, r.y0, r.z_axis},
                                {r.radius, r.y1 - r.y0, r.radius},
                                {r.colour[0], r.colour[1], r.colour[2]}});
      }
    stats_.boxes = boxes_.size();
    stats_.cylinders = cylinders_.size();
    if (!boxes_.empty() || !cylinders_.empty()) {
      glUseProgram(mesh_prog_);
      glUniformMatrix4fv(mu_.view, 1, GL_FALSE, view.data());
      glUniformMatrix4fv(mu_.proj, 1, GL_FALSE, proj.data());
      glUniform3fv(mu_.light, 1, light);
      glUniform1f(mu_.ambient, opt.ambient);
      if (!boxes_.empty()) {
        upload(box_inst_, boxes_.data(), boxes_.size() * sizeof(MeshInstance));
        glBindVertexArray(box_vao_);
        glDrawArraysInstanced(GL_TRIANGLES, 0, box_verts_, GLsizei(boxes_.size()));
      }
      if (!cylinders_.empty()) {
        upload(cyl_inst_, cylinders_.data(), cylinders_.size() * sizeof(MeshInstance));
        glBindVertexArray(cyl_vao_);
        glDrawArraysInstanced(GL_TRIANGLES, 0, cyl_verts_, GLsizei(cylinders_.size()));
      }
    }
  }

  // Spheres.
  if (opt.show_spheres && !v.spheres.empty()) {
    const SphereInstance* data = v.spheres.data();
    if (opt.sort_front_to_back) {
      const size_t n = v.spheres.size();
      sort_keys_.resize(n);
      sort_index_.resize(n);
      const Vec3f e = cam.eye();
      for (size_t i = 0; i < n; ++i) {
        const auto& c = v.spheres[i].centre;
        const float dx = c[0] - e[0], dy = c[1] - e[1], dz = c[2] - e[2];
        sort_keys_[i] = dx * dx + dy * dy + dz * dz;
      }
      std::iota(sort_index_.begin(), sort_index_.end(), 0u);
      std::sort(sort_index_.begin(), sort_index_.end(), [&](uint32_t a, uint32_t b) { return sort_keys_[a] < sort_keys_[b]; });
      sorted_.resize(n);
      for (size_t i = 0; i < n; ++i) sorted_[i] = v.spheres[sort_index_[i]];
      data = sorted_.data();
    }
    if (double(v.spheres.size()) * 3.0 > double(max_texture_buffer_))
      throw std::runtime_error("too many spheres for one frame: " + std::to_string(v.spheres.size()) +
                               " (GL_MAX_TEXTURE_BUFFER_SIZE " + std::to_string(max_texture_buffer_) + " texels)");
    upload(sphere_buf_, data, v.spheres.size() * sizeof(SphereInstance));
    const ColourLut lut = make_lut(v.colour_mode);
    glUseProgram(sphere_prog_);
    glUniformMatrix4fv(su_.view, 1, GL_FALSE, view.data());
    glUniformMatrix4fv(su_.proj, 1, GL_FALSE, proj.data());
    glUniform1i(su_.ortho, cam.orthographic ? 1 : 0);
    glUniform1f(su_.radius_scale, opt.radius_scale);
    glUniform1f(su_.cut_y, std::isfinite(opt.cut_y) ? opt.cut_y : 3.0e38f);
    glUniform3fv(su_.lut, kLutSize, lut.colours[0].data());
    glUniform1i(su_.lut_count, lut.count);
    glUniform1i(su_.lut_kind, lut.kind);
    glUniform2f(su_.range, v.value_min, v.value_max);
    glUniform4f(su_.depth, proj[10], proj[14], proj[11], proj[15]);
    glUniform3fv(su_.light, 1, light);
    glUniform1f(su_.ambient, opt.ambient);
    glUniform1f(su_.outline, opt.outline);
    glUniform2f(su_.viewport, float(width), float(height));
    glUniform2f(su_.inv_viewport, 2.f / float(width), 2.f / float(height));
    if (cam.orthographic)
      glUniform4f(su_.unproject, 1.f / proj[0], 1.f / proj[5], -proj[12] / proj[0], -proj[13] / proj[5]);
    else
      glUniform4f(su_.unproject, 1.f / proj[0], 1.f / proj[5], 0.f, 0.f);
    glActiveTexture(GL_TEXTURE0);
    glUniform1i(su_.spheres, 0);
    glBindVertexArray(sphere_vao_);
    // Pass 1: point sprites for every sphere that fits (the rest cull themselves).
    const float limit = opt.force_quads ? 0.f : max_point_size_;
    glEnable(GL_PROGRAM_POINT_SIZE);
    glBindTexture(GL_TEXTURE_BUFFER, sphere_tex_);
    glUniform1i(su_.mode, 0);
    glUniform1f(su_.max_point, limit);
    if (limit > 0.f) glDrawArrays(GL_POINTS, 0, GLsizei(v.spheres.size()));
    // Pass 2: quads for the big ones and those whose centre is off-screen (points are clipped
    // by their centre). A few are drawn twice near the threshold: harmless (same depth).
    collect_big_spheres(data, v.spheres.size(), view, proj, cam.orthographic, opt.radius_scale, opt.cut_y,
                        width, height, 0.9f * limit);
    if (!big_.empty()) {
      upload(big_buf_, big_.data(), big_.size() * sizeof(SphereInstance));
      glBindTexture(GL_TEXTURE_BUFFER, big_tex_);
      glUniform1i(su_.mode, 1);
      glDrawArrays(GL_TRIANGLES, 0, GLsizei(big_.size() * 6));
    }
    stats_.quad_spheres = big_.size();
    glBindTexture(GL_TEXTURE_BUFFER, 0);
    stats_.spheres = v.spheres.size();
  }

  // Wireframes (depth-tested) and force chains (on top, or depth-tested).
  build_lines(v, opt, opt.show_chains, float(width) / float(std::max(full_width, 1)));
  if (!opt.show_boxes) {  // drop the wireframe edges
    lines_.erase(lines_.begin(), lines_.begin() + std::ptrdiff_t(wire_lines_));
    wire_lines_ = 0;
  }
  if (!lines_.empty()) {
    upload(line_buf_, lines_.data(), lines_.size() * sizeof(LineInstance));
    draw_lines(0, wire_lines_, viewproj.data(), width, height);
    if (opt.chains_on_top) glDisable(GL_DEPTH_TEST);
    draw_lines(wire_lines_, lines_.size() - wire_lines_, viewproj.data(), width, height);
  }
  glEnable(GL_DEPTH_TEST);
  glBindVertexArray(0);
  glUseProgram(0);
  check_gl_error("drawing the scene");
}

void Renderer::draw_overlay(const SceneView& v, const RenderOptions& opt, int width, int height) {
  glViewport(0, 0, width, height);

  // Overlay: text, legend, jam marker.
  build_overlay(v, opt, width, height);
  if (!overlay_.vertices().empty()) {
    glDisable(GL_DEPTH_TEST);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    upload(overlay_buf_, overlay_.vertices().data(), overlay_.vertices().size() * sizeof(OverlayVertex));
    glUseProgram(overlay_prog_);
    glUniform2f(ou_viewport_, float(width), float(height));
    glBindVertexArray(overlay_vao_);
    glDrawArrays(GL_TRIANGLES, 0, GLsizei(overlay_.vertices().size()));
    glDisable(GL_BLEND);
  }
  glEnable(GL_DEPTH_TEST);
  glBindVertexArray(0);
  glUseProgram(0);
  check_gl_error("drawing the overlay");
}

}  // namespace spreadlab::render
