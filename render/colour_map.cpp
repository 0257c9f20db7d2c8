#include "render/colour_map.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace spreadlab::render {
namespace {

// Tableau-10-like categorical palette; no blue first (the blade is blue).
constexpr Rgb kCategorical[] = {
    {0.90f, 0.55f, 0.10f}, {0.30f, 0.70f, 0.30f}, {0.80f, 0.25f, 0.30f}, {0.60f, 0.45f, 0.75f},
    {0.20f, 0.65f, 0.70f}, {0.85f, 0.75f, 0.20f}, {0.55f, 0.35f, 0.25f}, {0.90f, 0.50f, 0.70f},
    {0.55f, 0.55f, 0.55f}, {0.60f, 0.75f, 0.15f}};
// Viridis control points.
constexpr Rgb kViridis[] = {{0.267f, 0.005f, 0.329f}, {0.283f, 0.141f, 0.458f}, {0.254f, 0.265f, 0.530f},
                            {0.207f, 0.372f, 0.553f}, {0.164f, 0.471f, 0.558f}, {0.128f, 0.567f, 0.551f},
                            {0.135f, 0.659f, 0.518f}, {0.267f, 0.749f, 0.441f}, {0.478f, 0.821f, 0.318f},
                            {0.741f, 0.873f, 0.150f}, {0.993f, 0.906f, 0.144f}};
constexpr Rgb kDiverging[] = {{0.23f, 0.30f, 0.75f}, {0.55f, 0.69f, 0.99f}, {0.87f, 0.87f, 0.87f},
                              {0.96f, 0.60f, 0.48f}, {0.71f, 0.02f, 0.15f}};

template <size_t N>
Rgb sample(const Rgb (&pts)[N], float t) {
  t = std::clamp(t, 0.f, 1.f) * float(N - 1);
  const size_t i = std::min(size_t(t), N - 2);
  const float f = t - float(i);
  return {pts[i][0] + f * (pts[i + 1][0] - pts[i][0]), pts[i][1] + f * (pts[i + 1][1] - pts[i][1]),
          pts[i][2] + f * (pts[i + 1][2] - pts[i][2])};
}

}  // namespace

uint32_t clump_hash(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

ColourLut make_lut(ColourMode mode) {
  ColourLut l;
  switch (mode) {
    case ColourMode::SizeClass:
    case ColourMode::ClumpId:
      l.kind = mode == ColourMode::SizeClass ? 0 : 2;
      l.count = int(std::size(kCategorical));
      std::copy(std::begin(kCategorical), std::end(kCategorical), l.colours.begin());
      break;
    case ColourMode::Speed:
    case ColourMode::UxOverU:
      l.kind = 1;
      l.count = kLutSize;
      for (int i = 0; i < kLutSize; ++i) {
        const float t = float(i) / float(kLutSize - 1);
        l.colours[size_t(i)] = mode == ColourMode::Speed ? sample(kViridis, t) : sample(kDiverging, t);
      }
      break;
    case ColourMode::InJam:
      l.kind = 3;
      l.count = 2;
      l.colours[0] = {0.62f, 0.62f, 0.65f};
      l.colours[1] = {0.95f, 0.30f, 0.05f};
      break;
  }
  return l;
}

Rgb sphere_colour(const ColourLut& l, float value, uint32_t clump, float vmin, float vmax) {
  switch (l.kind) {
    case 0: {
      const int i = std::max(0, int(std::floor(value + 0.5f)));
      return l.colours[size_t(i % l.count)];
    }
    case 2: return l.colours[size_t(clump_hash(clump) % uint32_t(l.count))];
    case 3: return l.colours[value > 0.5f ? 1 : 0];
    default: {
      const float span = vmax - vmin;
      float t = span != 0.f ? (value - vmin) / span : 0.f;
      t = std::clamp(t, 0.f, 1.f) * float(l.count - 1);
      const int i = std::min(int(t), l.count - 2);
      const float f = t - float(i);
      const Rgb &c0 = l.colours[size_t(i)], &c1 = l.colours[size_t(i + 1)];
      return {c0[0] + f * (c1[0] - c0[0]), c0[1] + f * (c1[1] - c0[1]), c0[2] + f * (c1[2] - c0[2])};
    }
  }
}

Rgb force_colour(float t) {
  constexpr Rgb pts[] = {{1.0f, 0.95f, 0.55f}, {1.0f, 0.70f, 0.15f}, {0.90f, 0.25f, 0.05f}, {0.55f, 0.0f, 0.05f}};
  return sample(pts, t);
}

const char* colour_mode_name(ColourMode m) {
  switch (m) {
    case ColourMode::SizeClass: return "class";
    case ColourMode::Speed: return "speed";
    case ColourMode::UxOverU: return "ux";
    case ColourMode::ClumpId: return "clump";
    case ColourMode::InJam: return "jam";
  }
  return "?";
}

ColourMode colour_mode_from_name(const std::string& n) {
  if (n == "class") return ColourMode::SizeClass;
  if (n == "speed") return ColourMode::Speed;
  if (n == "ux") return ColourMode::UxOverU;
  if (n == "clump") return ColourMode::ClumpId;
  if (n == "jam") return ColourMode::InJam;
  throw std::invalid_argument("unknown colour mode \"" + n + "\" (expected class, speed, ux, clump, jam)");
}

}  // namespace spreadlab::render
