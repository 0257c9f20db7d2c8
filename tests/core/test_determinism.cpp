// Determinism (engine/core/forces.cpp's per-pair slots and fixed-order gather, hash.cpp): a
// small random packing of spheres and two-sphere clumps settling under gravity with JKR and
// friction gives the same state_hash with 1 and 2 OpenMP threads and in two runs.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstdio>
#include <random>

#include "engine/contact/registry.h"
#include "engine/core/hash.h"
#include "engine/core/world.h"

using namespace spreadlab;

namespace {

struct Packing {
  uint64_t hash;
  size_t touching;  // sphere-sphere contact-steps over the run
};

Packing settle(int threads, int steps) {
  omp_set_num_threads(threads);
  Model m;
  Material mat;
  mat.gamma = 1.4e-3;
  mat.friction = 0.5;
  m.materials.push_back(mat);
  m.law = contact::make_law({"jkr", "viscoelastic_e", "mindlin", "none", {}});
  ClumpType a, b, c;
  a.shape = make_clump_template({{{0, 0, 0}, 10e-6}});
  b.shape = make_clump_template({{{0, 0, 0}, 7e-6}});
  c.shape = make_clump_template({{{-4e-6, 0, 0}, 8e-6}, {{5e-6, 1e-6, 0}, 7e-6}});
  m.types = {a, b, c};
  const double a0 = 26e-6, L = 8 * a0;  // lattice spacing, box width
  m.domain.periodic_y = true;
  m.domain.width = L;
  m.planes.push_back({{0, 0, 0}, {0, 0, 1}, 0});
  m.planes.push_back({{0, 0, 0}, {1, 0, 0}, 0});
  m.planes.push_back({{L, 0, 0}, {-1, 0, 0}, 0});
  m.stepping.dt = 0.25 * rayleigh_time(7e-6, mat);
  World w(std::move(m));
  std::mt19937_64 rng(7);
  auto uni = [&]() { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };  // [0, 1)
  for (int ix = 0; ix < 8; ++ix)
    for (int iy = 0; iy < 8; ++iy)
      for (int iz = 0; iz < 4; ++iz) {
        const Vec3 p{(ix + 0.5) * a0 + 2e-6 * (uni() - 0.5), (iy + 0.5) * a0 + 2e-6 * (uni() - 0.5),
                     12e-6 + iz * a0};
        const Quat q = normalized(Quat{uni() - 0.5, uni() - 0.5, uni() - 0.5, uni() - 0.5});
        w.add_clump(static_cast<int>(rng() % 3), p, q, {uni() - 0.5, uni() - 0.5, -0.5 + 0.5 * (uni() - 0.5)},
                    {1e4 * (uni() - 0.5), 1e4 * (uni() - 0.5), 0});
      }
  size_t touching = 0;
  for (int k = 0; k < steps; ++k) {
    w.step();
    for (uint8_t t : w.state().nb.touching) touching += t;
  }
  omp_set_num_threads(1);
  return {state_hash(w.state()), touching};
}

TEST(Determinism, SettlingJkrPackingHasTheSameStateHashFor1And2ThreadsAndTwoRuns) {
  const int steps = 2000;
  const Packing one = settle(1, steps);
  const Packing two = settle(2, steps);
  const Packing again = settle(1, steps);
  std::printf("determinism: hash 1 thread %s, 2 threads %s, rerun %s; %zu contacts\n",
              hash_hex(one.hash).c_str(), hash_hex(two.hash).c_str(), hash_hex(again.hash).c_str(),
              one.touching);
  EXPECT_GT(one.touching, 5000u);  // the packing is in contact (the check means something)
  EXPECT_EQ(one.hash, two.hash);
  EXPECT_EQ(one.hash, again.hash);
}

TEST(Determinism, HashHexIs16LowercaseDigits) {
  EXPECT_EQ(hash_hex(0xABCDEFull), "0000000000abcdef");
}

}  // namespace
