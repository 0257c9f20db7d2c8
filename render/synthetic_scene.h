// A synthetic spreading scene with no engine: a heap of spheres in front of the blade, the
// layer behind it and in the gap, the base cylinders, the domain outline and force chains.
// Used by the render tests, bench_render and demos. Deterministic for a given seed.
#pragma once
#include <cstdint>

#include "render/scene_view.h"

namespace spreadlab::render {

struct SyntheticSceneOptions {
  int spheres = 300;          // about this many (exactly, unless the lattice runs short)
  uint32_t seed = 1;
  float D = 45e-6f;           // m, mean particle diameter
  float width_over_D = 10.f;  // y extent
  float gap_over_D = 2.f;     // blade edge height over the base tops
  float chain_fraction = 0.3f;  // chains per sphere (0 = none)
  bool overlay = true;
};

// Blade colour used by the synthetic scene (tests look for it).
inline constexpr Rgb kSyntheticBladeColour{0.20f, 0.42f, 0.90f};

SceneView make_synthetic_scene(const SyntheticSceneOptions& opt = {});

}  // namespace spreadlab::render
