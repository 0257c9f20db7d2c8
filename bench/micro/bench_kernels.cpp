// Google Benchmark microbenchmarks of the engine's kernels (docs/performance.md): the JKR
// inversion, one contact evaluation through the law, and the stages of World::step on the
// settled spheres-5k bench scene (neighbour build, contact forces, integration, the plain
// spheres' half-kicks, the lists' move test), the sphere offsets on clumps-3's.
// Run: build/bin/bench_micro [--benchmark_filter=...]; threads via OMP_NUM_THREADS.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>

#include "bench/scenes.h"
#include "engine/contact/evaluate.h"
#include "engine/contact/jkr.h"
#include "engine/contact/registry.h"
#include "engine/core/forces.h"
#include "engine/core/integrate.h"
#include "engine/core/moves_lanes.h"
#include "engine/core/neighbours.h"

using namespace spreadlab;

namespace {

constexpr double kR = 8e-6, kGamma = 1.4e-3, kE = 1.15e9;

std::vector<double> overlaps(int n) {
  std::mt19937_64 rng(1);
  std::vector<double> d(n);
  const double dc = contact::jkr::critical_overlap(kR, kGamma, kE);
  for (auto& x : d) x = dc + (2e-8 - dc) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
  return d;
}

void BM_JkrContactRadiusCold(benchmark::State& st) {
  const auto d = overlaps(1024);
  size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(contact::jkr::contact_radius(d[i++ & 1023], kR, kGamma, kE));
  }
}
BENCHMARK(BM_JkrContactRadiusCold);

// A contact slowly loaded: each call starts from the previous radius (as the engine does).
void BM_JkrContactRadiusWarm(benchmark::State& st) {
  const double c = contact::jkr::c_coeff(kGamma, kE);
  double d = 0, s = 0;
  for (auto _ : st) {
    d += 1e-13;
    if (d > 2e-8) d = 0;
    s = contact::jkr::sqrt_contact_radius_warm(d, kR, c, static_cast<float>(s));
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_JkrContactRadiusWarm);

void BM_EvaluateJkrMindlin(benchmark::State& st) {
  Model m = bench::bench_model("spheres-1k");
  m.finalize();
  const auto d = overlaps(1024);
  contact::History h;
  contact::Geom g;
  g.n = {0, 0, 1};
  g.vt = {1e-3, 0, 0};
  g.vn = -1e-3;
  g.Rstar = kR;
  g.mstar = 1e-10;
  g.dt = 1e-8;
  size_t i = 0;
  Vec3 F, M;
  for (auto _ : st) {
    g.overlap = d[i++ & 1023];
    h.bonded = 1;
    benchmark::DoNotOptimize(contact::evaluate(m.law, m.pair(0, 0), g, kR, h, F, M));
  }
}
BENCHMARK(BM_EvaluateJkrMindlin);

bench::BenchWorld& scene5k() {
  static bench::BenchWorld w = bench::make_bench_world("spheres-5k", bench::default_cache_dir());
  return w;
}

void BM_NeighbourBuild(benchmark::State& st) {
  World& w = *scene5k().world;
  for (auto _ : st) update_neighbours(w.model(), w.state(), true);
  st.counters["spheres/s"] = benchmark::Counter(static_cast<double>(w.state().n_spheres()),
                                                benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_NeighbourBuild)->Unit(benchmark::kMillisecond);

// The force stage; argument: the widest lanes of the sphere-sphere contacts
// (Stepping::contact_lane_width: 8 in AVX-512 lanes where the CPU has them, 4 in AVX2 lanes, 0
// one at a time). The same bits at every width.
void BM_ComputeContacts(benchmark::State& st) {
  World& w = *scene5k().world;
  Model m = w.model();
  m.stepping.contact_lane_width = static_cast<int>(st.range(0));
  for (auto _ : st) compute_contacts(m, w.state());
  st.counters["spheres/s"] = benchmark::Counter(static_cast<double>(w.state().n_spheres()),
                                                benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ComputeContacts)->Arg(0)->Arg(4)->Arg(8)->Unit(benchmark::kMicrosecond);

void BM_Integrate(benchmark::State& st) {
  World& w = *scene5k().world;
  for (auto _ : st) {
    integrate_first_half(w.model(), w.state());
    update_spheres(w.model(), w.state());
    integrate_second_half(w.model(), w.state());
  }
  st.counters["spheres/s"] = benchmark::Counter(static_cast<double>(w.state().n_spheres()),
                                                benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Integrate)->Unit(benchmark::kMicrosecond);

// The sphere offsets and positions of the clumps-3 bench bed's clumps (three-sphere clumps) from
// their orientations; argument 1: four clumps at a time in AVX2 lanes (spheres_clumps, as
// World::step), 0: one clump at a time (spheres_clump, two spheres in SSE2 lanes). The same bits.
void BM_SphereOffsets(benchmark::State& st) {
  static bench::BenchWorld w = bench::make_bench_world("clumps-3", bench::default_cache_dir());
  const Model& m = w.world->model();
  State& s = w.world->state();
  const size_t nc = s.n_clumps();
  for (auto _ : st) {
    for (size_t c0 = 0; c0 < nc; c0 += 4) {
      const size_t c1 = std::min(c0 + 4, nc);
      if (st.range(0) != 0) {
        spheres_clumps(m, s, c0, c1);
      } else {
        for (size_t c = c0; c < c1; ++c) spheres_clump(m, s, c);
      }
    }
    benchmark::ClobberMemory();
  }
  st.counters["spheres/s"] = benchmark::Counter(static_cast<double>(s.n_spheres()),
                                                benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SphereOffsets)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The plain spheres' two half-kicks on spheres-5k's bed (its forces not recomputed, as
// BM_Integrate); argument 8: eight spheres at a time in AVX-512 lanes where the CPU has them
// (first/second_half_plain_sphere_oct, as World::step on a sphere bed), 0: four at a time one
// sphere after another (first/second_half_plain_spheres). The same bits.
void BM_PlainSphereKicks(benchmark::State& st) {
  World& w = *scene5k().world;
  const Model& m = w.model();
  State& s = w.state();
  const size_t nc = s.n_clumps();
  const bool octs = st.range(0) == 8;
  long bad = -1;
  for (auto _ : st) {
    for (size_t c = 0; c < nc; c += 8) {
      if (octs && c + 8 <= nc && first_half_plain_sphere_oct(m, s, c)) continue;
      for (size_t q = c; q < std::min(c + 8, nc); q += 4) first_half_plain_spheres(m, s, q, std::min(q + 4, nc));
    }
    for (size_t c = 0; c < nc; c += 8) {
      if (octs && c + 8 <= nc && second_half_plain_sphere_oct(m, s, c, 1e300, bad)) continue;
      for (size_t q = c; q < std::min(c + 8, nc); q += 4) second_half_plain_spheres(m, s, q, std::min(q + 4, nc));
    }
    benchmark::ClobberMemory();
  }
  st.counters["spheres/s"] = benchmark::Counter(static_cast<double>(s.n_spheres()),
                                                benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_PlainSphereKicks)->Arg(0)->Arg(8)->Unit(benchmark::kMicrosecond);

// World::step's test of the neighbour list's validity (the two largest squared moves since its
// build) over spheres-5k's spheres; argument 8: eight at a time in AVX-512 lanes (add_moves_oct),
// 0: one at a time. The same two largest.
void BM_MoveTest(benchmark::State& st) {
  World& w = *scene5k().world;
  const State& s = w.state();
  const size_t n = s.n_spheres();
  const double width = w.model().domain.periodic_y ? w.model().domain.width : 0.0;
  const bool octs = st.range(0) == 8;
  for (auto _ : st) {
    LargestTwo moved, unused;
    MovesLanes lanes;
    size_t i = 0;
    if (octs)
      for (; i + 8 <= n && add_moves_oct(lanes, s, i, width, nullptr); i += 8) {
      }
    for (; i < n; ++i) {
      Vec3 d = s.sphere_pos[i] - s.nb.ref_pos[i];
      d.y = min_image(d.y, width);
      moved.add(norm2(d));
    }
    lanes.merge_into(moved, unused);
    benchmark::DoNotOptimize(moved);
  }
  st.counters["spheres/s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_MoveTest)->Arg(0)->Arg(8)->Unit(benchmark::kMicrosecond);

void BM_Step(benchmark::State& st) {
  // a world of its own: the benchmarks above move the spheres without their forces (BM_Integrate)
  // and load the springs without moving them, so that stepping their state can blow up
  static bench::BenchWorld own = bench::make_bench_world("spheres-5k", bench::default_cache_dir());
  World& w = *own.world;
  for (auto _ : st) w.step();
  st.counters["sphere-steps/s"] = benchmark::Counter(static_cast<double>(w.state().n_spheres()),
                                                     benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Step)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
