// Test helper shared by the renderer's tests (tests/render, tests/render_engine,
// tests/app_view): an RGBA image read back from GL and the colour checks they make on it.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "render/scene_view.h"

namespace spreadlab::test {

struct Image {
  int w = 0, h = 0;
  std::vector<uint8_t> px;  // RGBA, top row first
  // The pixel at (x, y), clamped to the image.
  std::array<int, 3> at(int x, int y) const {
    x = std::clamp(x, 0, w - 1);
    y = std::clamp(y, 0, h - 1);
    const size_t i = (static_cast<size_t>(y) * static_cast<size_t>(w) + static_cast<size_t>(x)) * 4;
    return {px[i], px[i + 1], px[i + 2]};
  }
};

inline std::array<int, 3> to8(const render::Rgb& c) {
  return {int(std::lround(c[0] * 255.f)), int(std::lround(c[1] * 255.f)), int(std::lround(c[2] * 255.f))};
}

// Every channel within tol (0..255).
inline bool near(const std::array<int, 3>& a, const std::array<int, 3>& b, int tol) {
  for (size_t k = 0; k < 3; ++k)
    if (std::abs(a[k] - b[k]) > tol) return false;
  return true;
}

// Same hue family: the shaded colour is the base colour times a factor (lighting, rim), so the
// channels' shares of the sum match the base's within tol; near-black pixels never match.
inline bool shade_of(const std::array<int, 3>& px, const render::Rgb& base, float tol) {
  const float sum_b = base[0] + base[1] + base[2];
  const float sum_p = float(px[0] + px[1] + px[2]) / 255.f;
  if (sum_p < 0.05f) return false;
  for (size_t k = 0; k < 3; ++k)
    if (std::fabs(float(px[k]) / 255.f / sum_p - base[k] / sum_b) > tol) return false;
  return true;
}

}  // namespace spreadlab::test
