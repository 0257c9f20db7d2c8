// Test helper of tests/core: a small random packing settling under gravity — spheres and
// two-sphere clumps on a jittered lattice with random orientations, velocities and spins, in a
// periodic-y box with a floor and two end walls, JKR + friction (optionally rolling
// resistance). The determinism and the performance-path tests step it and compare hashes.
#pragma once
#include <cstdint>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include "engine/contact/registry.h"
#include "engine/core/world.h"

namespace spreadlab::test {

struct PackingSpec {
  uint64_t seed = 7;
  double spacing = 26e-6;     // m, lattice spacing (the box is 8 spacings wide and long)
  int layers = 4;             // lattice layers in z
  std::vector<std::vector<SphereSpec>> shapes;  // clump types, drawn uniformly
  bool rolling = false;       // epsd rolling resistance (mu_r 0.1): the generic law path
  int parallel_min_spheres = -1;  // -1: the engine's default
  // a one-sphere type's centre written as -0 (the same point): the stepping then takes the
  // general clump path, not the lone sphere's (ClumpType::lone_at_origin needs +0)
  bool general_sphere_path = false;
  double skin = 0;  // m, Verlet skin (0: the engine's default, 0.4 x the smallest radius)
  int contact_lane_width = 8;  // Stepping::contact_lane_width
  bool balance_threads = true;  // Stepping::balance_threads
  bool close_list = true;  // Stepping::close_list
  bool skin_tune = false;  // Stepping::skin_tune
  bool gravity = true;     // false: none (the clumps keep their velocities until they touch)
  double z0 = 12e-6;       // m, the lowest layer's height (its larger spheres touch the floor)
};

// The packing the threaded-step tests compare across thread counts: spheres and two-sphere
// clumps in 5 layers, split among the threads however small (parallel_min_spheres = 0).
inline PackingSpec threaded_spec(uint64_t seed) {
  PackingSpec spec;
  spec.seed = seed;
  spec.spacing = 24e-6;
  spec.layers = 5;
  spec.shapes = {{{{0, 0, 0}, 9e-6}}, {{{-4e-6, 0, 0}, 8e-6}, {{5e-6, 1e-6, 0}, 7e-6}}};
  spec.parallel_min_spheres = 0;
  return spec;
}

inline std::unique_ptr<World> small_packing(const PackingSpec& spec) {
  Model m;
  Material mat;
  mat.gamma = 1.4e-3;
  mat.friction = 0.5;
  mat.rolling_friction = spec.rolling ? 0.1 : 0.0;
  m.materials.push_back(mat);
  m.law = contact::make_law({"jkr", "viscoelastic_e", "mindlin", spec.rolling ? "epsd" : "none", {}});
  if (spec.parallel_min_spheres >= 0) m.stepping.parallel_min_spheres = spec.parallel_min_spheres;
  double r_min = 1e300;
  for (const auto& shape : spec.shapes) {
    ClumpType t;
    t.shape = make_clump_template(shape);
    if (spec.general_sphere_path && t.shape.centres.size() == 1) t.shape.centres[0].x = -0.0;
    m.types.push_back(t);
    for (const auto& s : shape) r_min = std::min(r_min, s.radius);
  }
  const double a0 = spec.spacing, L = 8 * a0;
  m.domain.periodic_y = true;
  m.domain.width = L;
  m.planes.push_back({{0, 0, 0}, {0, 0, 1}, 0});
  m.planes.push_back({{0, 0, 0}, {1, 0, 0}, 0});
  m.planes.push_back({{L, 0, 0}, {-1, 0, 0}, 0});
  m.stepping.dt = 0.25 * rayleigh_time(r_min, mat);
  m.stepping.skin = spec.skin;
  m.stepping.contact_lane_width = spec.contact_lane_width;
  m.stepping.balance_threads = spec.balance_threads;
  m.stepping.close_list = spec.close_list;
  m.stepping.skin_tune = spec.skin_tune;
  if (!spec.gravity) m.stepping.gravity = {0, 0, 0};
  auto world = std::make_unique<World>(std::move(m));
  World& w = *world;
  std::mt19937_64 rng(spec.seed);
  auto uni = [&]() { return static_cast<double>(rng() >> 11) * 0x1.0p-53 - 0.5; };  // [-0.5, 0.5)
  const uint64_t n_types = spec.shapes.size();
  for (int ix = 0; ix < 8; ++ix)
    for (int iy = 0; iy < 8; ++iy)
      for (int iz = 0; iz < spec.layers; ++iz) {
        // one draw per line: the order of the draws is fixed (not left to argument evaluation)
        const Vec3 p{(ix + 0.5) * a0 + 2e-6 * uni(), (iy + 0.5) * a0 + 2e-6 * uni(), spec.z0 + iz * a0};
        const Quat q = normalized(Quat{uni(), uni(), uni(), uni()});
        const Vec3 v{uni(), uni(), -0.5 + 0.5 * uni()};
        const Vec3 w_spin{1e4 * uni(), 1e4 * uni(), 0};
        const int type = static_cast<int>(rng() % n_types);
        w.add_clump(type, p, q, v, w_spin);
      }
  return world;
}

}  // namespace spreadlab::test
