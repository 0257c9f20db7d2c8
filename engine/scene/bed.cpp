#include "engine/scene/bed.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/core/results_version.h"
#include "engine/core/state_io.h"
#include "engine/util/atomic_file.h"
#include "engine/util/errors.h"
#include "engine/util/rng.h"

namespace spreadlab::scene {

std::string bed_cache_key(const Scene& s) {
  std::vector<std::string> keys = {"powder.", "material.", "walls.", "contact.", "domain.", "base.", "bed.heap",
                                   "bed.insert", "bed.settle", "run.seed", "run.dt_factor", "blade.start",
                                   "blade.thickness", "blade.height"};
  // the heap is poured through the air when there is air drag; without it the air keys do not
  // matter (and the keys of beds made before the air existed stay valid)
  if (s.num("air.viscosity_multiplier") > 0) keys.push_back("air.");
  // and the engine's results version: a bed another version poured is not this version's bed
  return s.hash_of(keys, results_salt());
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

std::string bed_cache_path(const Scene& s) { return bed_cache_dir(s) + "/bed-" + bed_cache_key(s) + ".state"; }

std::string bed_partial_path(const Scene& s) { return bed_cache_dir(s) + "/bed-" + bed_cache_key(s) + ".partial"; }

namespace {

// The whole file at `path` into `data`; false when it cannot be opened (none yet).
bool read_whole_file(const std::string& path, std::string& data) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::stringstream ss;
  ss << in.rdbuf();
  data = ss.str();
  return true;
}

// A partial pour (the settling world of one phase and its clocks), saved between settle chunks.
// Format: "SLPOUR01", int32 phase (0 soft pre-settle, 1 relax at full stiffness), int64 steps
// so far, double t_begin, t_min, t_max of the phase, double soft time, uint64 FNV of the
// header, then the world's state (write_state, with its own checksum).
constexpr char kPourMagic[8] = {'S', 'L', 'P', 'O', 'U', 'R', '0', '1'};

struct PourClock {
  int32_t phase = 0;
  int64_t steps = 0;
  double t_begin = 0, t_min = 0, t_max = 0;  // s, of the phase's settle()
  double soft_time = 0;                      // s, simulated in the soft phase (once it has ended)
};

void save_partial(const std::string& path, const PourClock& c, const State& st) {
  std::string out(kPourMagic, 8);
  put_bytes(out, &c.phase, sizeof c.phase);
  put_bytes(out, &c.steps, sizeof c.steps);
  for (double v : {c.t_begin, c.t_min, c.t_max, c.soft_time}) put_bytes(out, &v, sizeof v);
  const uint64_t sum = fnv64(out.data(), out.size());
  put_bytes(out, &sum, sizeof sum);
  write_state(st, out);
  make_dirs(std::filesystem::path(path).parent_path().string());
  write_file_atomic(path, out);
}

// Reads a partial pour; false when there is none or it does not fit this powder (then the pour
// starts again: a corrupt or stale partial costs time, never a wrong bed).
bool load_partial(const std::string& path, size_t n_clumps, PourClock& c, State& st) {
  std::string data;
  if (!read_whole_file(path, data)) return false;
  try {
    if (data.size() < 8 || data.compare(0, 8, std::string(kPourMagic, 8)) != 0) return false;
    size_t pos = 8;
    get_bytes(data, pos, &c.phase, sizeof c.phase, path);
    get_bytes(data, pos, &c.steps, sizeof c.steps, path);
    for (double* v : {&c.t_begin, &c.t_min, &c.t_max, &c.soft_time}) get_bytes(data, pos, v, sizeof *v, path);
    uint64_t sum = 0;
    const uint64_t expect = fnv64(data.data(), pos);
    get_bytes(data, pos, &sum, sizeof sum, path);
    if (sum != expect || (c.phase != 0 && c.phase != 1)) return false;
    read_state(data, pos, st, path);
  } catch (const InputError&) {
    return false;
  }
  return st.n_clumps() == n_clumps;
}

// Steps `w` until the kinetic energy per clump is below `ke_max` (checked every 200 steps,
// after at least clock.t_min s of the phase) or clock.t_max s have passed. Between chunks it
// saves the partial pour when the checkpoint interval has passed or options.stop() asks
// (then returns false: interrupted). clock.steps counts the steps.
bool settle(World& w, double ke_max, PourClock& clock, const BedOptions& options, const std::string& phase,
            const std::string& partial_path, double& ke) {
  const int64_t every = 200;
  auto last_save = std::chrono::steady_clock::now();
  for (;;) {
    w.run(every);
    clock.steps += every;
    const double t = w.state().time - clock.t_begin;
    ke = kinetic_energy_per_clump(w.model(), w.state());
    if (options.progress) options.progress(phase, std::min(1.0, t / clock.t_max));
    if (t >= clock.t_max || (t >= clock.t_min && ke < ke_max)) return true;
    const bool stop = options.stop && options.stop();
    const auto now = std::chrono::steady_clock::now();
    if (stop || (options.checkpoint_seconds > 0 &&
                 std::chrono::duration<double>(now - last_save).count() >= options.checkpoint_seconds)) {
      save_partial(partial_path, clock, w.state());
      last_save = now;
      if (stop) return false;
    }
  }
}

// Loads the settled bed from the cache into `world`; false when there is none that fits.
bool load_cached_bed(const std::string& path, World& world, BedInfo& info) {
  std::string data;
  if (!read_whole_file(path, data)) return false;
  State st;
  size_t pos = 0;
  try {
    read_state(data, pos, st, path);
  } catch (const InputError&) {
    return false;  // a stale or corrupt cache entry is rebuilt
  }
  if (st.n_clumps() != world.model().types.size()) return false;
  world.state() = std::move(st);
  world.set_ready();
  info.from_cache = true;
  info.ke_per_clump = kinetic_energy_per_clump(world.model(), world.state());
  return true;
}

}  // namespace

BedInfo make_bed(const Scene& s, const CaseParams& c, World& world, const ProgressFn& progress) {
  BedOptions options;
  options.progress = progress;
  return make_bed(s, c, world, options);
}

BedInfo make_bed(const Scene& s, const CaseParams& c, World& world, const BedOptions& options) {
  BedInfo info;
  const auto t_wall = std::chrono::steady_clock::now();
  const bool use_cache = s.flag("bed.cache");
  if (use_cache) {
    info.cache_path = bed_cache_path(s);
    if (load_cached_bed(info.cache_path, world, info)) return info;
  }
  const std::string partial = bed_partial_path(s);
  const size_t n_clumps = world.model().types.size();
  const double ke_max = s.num("bed.settle_ke_per_clump");
  const double t_max = s.num("bed.settle_max_time");
  const double relax = s.num("bed.settle_relax_time");
  PourClock clock;
  State saved;
  info.resumed = load_partial(partial, n_clumps, clock, saved);
  State& st = world.state();
  double ke = 0;
  if (!info.resumed || clock.phase == 0) {
    // soft pre-settle
    // the lattice is made again on a resumed pour too (it is deterministic), so that the full-
    // stiffness world below is built the same way whether or not the pour was interrupted
    insert_clumps(s, c, world);
    World soft(soften(world.model(), s, s.num("bed.settle_soft_factor")));
    if (info.resumed) {
      soft.state() = std::move(saved);
      soft.set_ready();
    } else {
      for (size_t k = 0; k < st.n_clumps(); ++k) soft.add_clump(st.clump_type[k], st.pos[k], st.quat[k]);
      soft.state().blade = st.blade;
      // the heap must at least fall its height: t_min = sqrt(2 h / g)
      double ztop = 0;
      for (const auto& p : st.pos) ztop = std::max(ztop, p.z);
      clock = PourClock{0, 0, soft.state().time, std::sqrt(2 * ztop / 9.81), t_max, 0};
    }
    if (!settle(soft, ke_max, clock, options, "pouring (soft)", partial, ke)) {
      info.interrupted = true;
      return info;
    }
    clock.soft_time = soft.state().time;
    // relax at full stiffness, from the soft bed's clumps (contact history starts afresh)
    st.pos = soft.state().pos;
    st.quat = soft.state().quat;
    st.vel = soft.state().vel;
    st.angmom = soft.state().angmom;
    st.omega = soft.state().omega;
    st.nb = NeighbourList{};
    st.walls.clear();
    world.invalidate();
    clock.phase = 1;
    clock.t_begin = st.time;
    clock.t_min = relax;
    clock.t_max = std::max(relax, t_max - clock.soft_time);
  } else {
    world.state() = std::move(saved);
    world.set_ready();
  }
  info.settle_time = clock.soft_time;
  if (relax > 0) {
    if (!settle(world, ke_max, clock, options, "settling", partial, ke)) {
      info.interrupted = true;
      info.steps = clock.steps;
      return info;
    }
    info.settle_time += st.time - clock.t_begin;
  }
  info.steps = clock.steps;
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
  std::error_code ec;
  std::filesystem::remove(partial, ec);
  info.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_wall).count();
  return info;
}

}  // namespace spreadlab::scene
