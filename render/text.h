// Overlay geometry in pixels (y down from the top-left): text with stb_easy_font (no window or
// ImGui needed, so it works headless), filled rectangles. Appends triangles to a vertex list.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace spreadlab::render {

using Rgba8 = std::array<uint8_t, 4>;

struct OverlayVertex {
  float x, y;
  Rgba8 colour;
};

class OverlayBuilder {
 public:
  void clear() { verts_.clear(); }
  void rect(float x, float y, float w, float h, Rgba8 c);
  // Text at (x, y) = top-left, `scale` times the 7-pixel-high stb_easy_font glyphs.
  void text(float x, float y, const std::string& s, Rgba8 c, float scale);
  static float text_width(const std::string& s, float scale);
  static float text_height(const std::string& s, float scale);
  const std::vector<OverlayVertex>& vertices() const { return verts_; }

 private:
  std::vector<OverlayVertex> verts_;
  std::vector<char> scratch_;
};

}  // namespace spreadlab::render
