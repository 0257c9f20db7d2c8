#include "render/text.h"

#include <stb/stb_easy_font.h>

namespace spreadlab::render {

void OverlayBuilder::rect(float x, float y, float w, float h, Rgba8 c) {
  const OverlayVertex a{x, y, c}, b{x + w, y, c}, d{x + w, y + h, c}, e{x, y + h, c};
  verts_.insert(verts_.end(), {a, b, d, a, d, e});
}

void OverlayBuilder::text(float x, float y, const std::string& s, Rgba8 c, float scale) {
  if (s.empty()) return;
  // stb_easy_font: 4 vertices (x, y, z, rgba8) = 16 bytes per quad corner; ~270 bytes a char.
  scratch_.resize(s.size() * 300 + 64);
  std::string copy = s;
  unsigned char col[4] = {c[0], c[1], c[2], c[3]};
  const int quads = stb_easy_font_print(0.f, 0.f, copy.data(), col, scratch_.data(), int(scratch_.size()));
  struct V { float x, y, z; unsigned char c[4]; };
  const V* v = reinterpret_cast<const V*>(scratch_.data());
  for (int q = 0; q < quads; ++q) {
    OverlayVertex p[4];
    for (int k = 0; k < 4; ++k) p[k] = {x + v[4 * q + k].x * scale, y + v[4 * q + k].y * scale, c};
    verts_.insert(verts_.end(), {p[0], p[1], p[2], p[0], p[2], p[3]});
  }
}

float OverlayBuilder::text_width(const std::string& s, float scale) {
  std::string copy = s;
  return float(stb_easy_font_width(copy.data())) * scale;
}

float OverlayBuilder::text_height(const std::string& s, float scale) {
  std::string copy = s;
  stb_easy_font_spacing(0.f);
  return float(stb_easy_font_height(copy.data())) * scale;
}

}  // namespace spreadlab::render
