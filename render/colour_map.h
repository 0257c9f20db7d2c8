// Colour maps per ColourMode, the same on the CPU (legend, tests) and on the GPU (the sphere
// shader gets the LUT below as a uniform array and does the same lookup).
//   SizeClass  categorical: value = class index 0, 1, 2... (palette, repeats after 10)
//   Speed      sequential (viridis-like) over [value_min, value_max]
//   UxOverU    diverging (blue - white - red) over [value_min, value_max]
//   ClumpId    categorical by a hash of the clump id (value unused)
//   InJam      value > 0.5: highlighted (orange-red); else muted grey
#pragma once
#include <array>
#include <cstdint>
#include <string>

#include "render/scene_view.h"

namespace spreadlab::render {

constexpr int kLutSize = 32;

struct ColourLut {
  std::array<Rgb, kLutSize> colours{};
  int count = 0;   // entries used
  int kind = 0;    // 0 categorical by value, 1 continuous by value, 2 categorical by clump hash, 3 binary
};

ColourLut make_lut(ColourMode mode);
// The colour of one sphere (what the shader computes before lighting).
Rgb sphere_colour(const ColourLut& lut, float value, uint32_t clump, float vmin, float vmax);
uint32_t clump_hash(uint32_t id);  // same as the shader's
// A continuous map for force chains (weak = pale yellow, strong = dark red), t in [0,1].
Rgb force_colour(float t);
const char* colour_mode_name(ColourMode m);
ColourMode colour_mode_from_name(const std::string& n);  // "class", "speed", "ux", "clump", "jam"; throws

}  // namespace spreadlab::render
