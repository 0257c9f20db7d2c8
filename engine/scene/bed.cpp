#include "engine/scene/bed.h"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/core/state_io.h"
#include "engine/util/atomic_file.h"
#include "engine/util/errors.h"
#include "engine/util/rng.h"

namespace spreadlab::scene {

std::string bed_cache_key(const Scene& s) {
  return s.hash_of({"powder.", "material.", "walls.", "contact.", "domain.", "base.", "bed.heap",
                    "bed.insert", "bed.settle", "run.seed", "run.dt_factor", "blade.start",
                    "blade.thickness", "blade.height"});
}

std::string bed_cache_dir(const Scene& s) {
  if (!s.str("bed.cache_dir").empty()) return s.str("bed.cache_dir");
  if (const char* e = std::getenv("SPREADLAB_CACHE")) return std::string(e) + "/beds";
  if (const char* h = std::getenv("HOME")) return std::string(h) + "/.cache/spreadlab/beds";
  return ".spreadlab-cache/beds";
}

double kinetic_energy_per_clump(const Model& m, const State& st) {
  double ke = 0;
  for (size_t c = 0; c < st.n_clumps(); ++c) {
    const ClumpType& t = m.types[static_cast<size_t>(st.clump_type[c])];
    ke += 0.5 * t.mass * norm2(st.vel[c]) + 0.5 * dot(st.omega[c], st.angmom[c]);
  }
  return st.n_clumps() ? ke / static_cast<double>(st.n_clumps()) : 0.0;
}

void insert_clumps(const Scene& s, const CaseParams& c, World& world) {
  const Model& m = world.model();
  double bmax = 0;
  for (const auto& t : m.types) bmax = std::max(bmax, t.shape.bounding_radius);
  const double sp = s.num("bed.insert_spacing") * 2 * bmax;
  const int ny = std::max(1, static_cast<int>(std::floor(c.width / sp)));
  const double dy = c.width / ny;
  const int nx = static_cast<int>(std::floor((c.heap_length - 0.02 * c.D) / sp));
  if (nx < 1)
    throw InputError(s.source() + ": key 'bed.heap_length_over_D': the heap region is shorter than one clump");
  Rng rng(static_cast<uint64_t>(s.integer("run.seed")) * 0x9E3779B97F4A7C15ull + 17);
  const double x0 = c.x_start + 0.01 * c.D + 0.5 * sp;
  for (size_t k = 0; k < m.types.size(); ++k) {
    const size_t layer = k / static_cast<size_t>(nx * ny), in = k % static_cast<size_t>(nx * ny);
    const int ix = static_cast<int>(in % static_cast<size_t>(nx)), iy = static_cast<int>(in / static_cast<size_t>(nx));
    const Vec3 pos{x0 + ix * sp, (iy + 0.5) * dy, 0.5 * sp + static_cast<double>(layer) * sp};
    // uniform random orientation (Shoemake)
    const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
    const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
    const Quat q{a * std::sin(6.283185307179586 * u2), a * std::cos(6.283185307179586 * u2),
                 b * std::sin(6.283185307179586 * u3), b * std::cos(6.283185307179586 * u3)};
    world.add_clump(static_cast<int>(k), pos, q);
  }
  State& st = world.state();
  st.blade.x_front = c.x_start;
  st.blade.z_edge = st.blade.target_z_edge = 0;
  st.blade.speed = 0;
  st.blade.lift_speed = s.num("blade.lift_speed");
}

namespace {

// Steps `w` until the kinetic energy per clump is below `ke_max` (checked every `every` steps,
// after at least `t_min` s) or `t_max` s have passed. Returns the final energy.
double settle(World& w, double ke_max, double t_min, double t_max, const ProgressFn& progress,
              const std::string& phase, int64_t& steps) {
  const double t_begin = w.state().time;
  const int64_t every = 200;
  double ke = 1e300;
  for (;;) {
    w.run(every);
    steps += every;
    const double t = w.state().time - t_begin;
    ke = kinetic_energy_per_clump(w.model(), w.state());
    if (progress) progress(phase, std::min(1.0, t / t_max));
    if (t >= t_max || (t >= t_min && ke < ke_max)) break;
  }
  return ke;
}

}  // namespace

BedInfo make_bed(const Scene& s, const CaseParams& c, World& world, const ProgressFn& progress) {
  BedInfo info;
  const auto t_wall = std::chrono::steady_clock::now();
  const bool use_cache = s.flag("bed.cache");
  if (use_cache) {
    info.cache_path = bed_cache_dir(s) + "/bed-" + bed_cache_key(s) + ".state";
    std::ifstream in(info.cache_path, std::ios::binary);
    if (in) {
      std::stringstream ss;
      ss << in.rdbuf();
      const std::string data = ss.str();
      State st;
      size_t pos = 0;
      try {
        read_state(data, pos, st, info.cache_path);
        if (st.n_clumps() == world.model().types.size()) {
          world.state() = std::move(st);
          world.set_ready();
          info.from_cache = true;
          info.ke_per_clump = kinetic_energy_per_clump(world.model(), world.state());
          return info;
        }
      } catch (const InputError&) {
        // a stale or corrupt cache entry is rebuilt
      }
    }
  }
  insert_clumps(s, c, world);
  const double ke_max = s.num("bed.settle_ke_per_clump");
  const double t_max = s.num("bed.settle_max_time");
  // soft pre-settle
  World soft(soften(world.model(), s, s.num("bed.settle_soft_factor")));
  for (size_t k = 0; k < world.state().n_clumps(); ++k)
    soft.add_clump(world.state().clump_type[k], world.state().pos[k], world.state().quat[k]);
  soft.state().blade = world.state().blade;
  // the heap must at least fall its height: t_min = sqrt(2 h / g)
  double ztop = 0;
  for (const auto& p : world.state().pos) ztop = std::max(ztop, p.z);
  const double t_fall = std::sqrt(2 * ztop / 9.81);
  settle(soft, ke_max, t_fall, t_max, progress, "pouring (soft)", info.steps);
  info.settle_time = soft.state().time;
  // relax at full stiffness
  State& st = world.state();
  st.pos = soft.state().pos;
  st.quat = soft.state().quat;
  st.vel = soft.state().vel;
  st.angmom = soft.state().angmom;
  st.omega = soft.state().omega;
  st.nb = NeighbourList{};
  for (auto& wc : st.wall_contacts) wc = WallContact{};
  world.invalidate();
  const double relax = s.num("bed.settle_relax_time");
  if (relax > 0) {
    const double t0 = st.time;
    info.ke_per_clump = settle(world, ke_max, relax, std::max(relax, t_max - info.settle_time), progress,
                               "settling", info.steps);
    info.settle_time += st.time - t0;
  }
  if (!world.ready()) world.prepare();
  info.ke_per_clump = kinetic_energy_per_clump(world.model(), st);
  // the bed starts at t = 0, step 0
  st.time = 0;
  st.step = 0;
  if (use_cache) {
    make_dirs(bed_cache_dir(s));
    std::string data;
    write_state(st, data);
    write_file_atomic(info.cache_path, data);
  }
  info.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_wall).count();
  return info;
}

}  // namespace spreadlab::scene
