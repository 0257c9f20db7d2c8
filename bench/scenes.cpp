#include "bench/scenes.h"

#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>

#include "engine/contact/registry.h"
#include "engine/core/state_io.h"
#include "engine/scene/powder.h"
#include "engine/util/atomic_file.h"
#include "engine/util/errors.h"

namespace spreadlab::bench {

namespace {

// Bump when the generation below changes: old cache files are then ignored.
constexpr int kGenVersion = 2;
constexpr double kWidth = 450e-6;   // m, periodic y (10 D)
constexpr double kDepth = 450e-6;   // m, settled bed depth aimed at (10 D)
constexpr double kPhi = 0.58;       // solid fraction assumed to size the box

struct Spec {
  enum Kind { Spheres, Clumps3, PaperLite } kind = Spheres;
  int n = 0;  // spheres (Spheres) or clumps
};

Spec parse(const std::string& name) {
  Spec s;
  if (name == "clumps-3") return {Spec::Clumps3, 1700};
  if (name == "clumps-paper-lite") return {Spec::PaperLite, 2000};
  if (name.rfind("spheres-", 0) == 0 && name.size() > 9 && name.back() == 'k') {
    const std::string num = name.substr(8, name.size() - 9);
    char* end = nullptr;
    const long k = std::strtol(num.c_str(), &end, 10);
    if (end && *end == 0 && k >= 1 && k <= 2000) return {Spec::Spheres, static_cast<int>(k * 1000)};
  }
  throw InputError("bench: unknown scene '" + name +
                   "' (known: spheres-<N>k e.g. spheres-20k, clumps-3, clumps-paper-lite)");
}

Material steel(double e_factor, double restitution) {
  Material m;
  m.E = 2.1e9 * e_factor;
  m.nu = 0.3;
  m.rho = 7980;
  m.restitution = restitution;
  m.friction = 0.5;
  m.gamma = 1.4e-3 * std::pow(e_factor, 0.4);  // paper Eq. 4 for the soft settling stages
  return m;
}

ClumpType sphere_type(double r) {
  ClumpType t;
  t.shape.centres = {Vec3{}};
  t.shape.radii = {r};
  t.shape.volume = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double i = 0.4 * t.shape.volume * r * r;
  t.shape.inertia_per_density = {i, i, i};
  t.shape.bounding_radius = r;
  t.shape.d_a = 2 * r;
  t.shape.name = "sphere";
  return t;
}

// Clump types and the sequence of types to insert.
void make_types(const Spec& sp, Model& m, std::vector<int>& order) {
  std::mt19937_64 rng(20261213);
  if (sp.kind == Spec::Spheres) {
    std::map<int, int> by_q;  // quantised diameter (0.25 um units) -> type
    for (int i = 0; i < sp.n; ++i) {
      const int q = 80 + static_cast<int>(powder::uniform01(rng) * 101);  // 20.00 .. 45.00 um
      auto it = by_q.find(q);
      if (it == by_q.end()) {
        it = by_q.emplace(q, static_cast<int>(m.types.size())).first;
        m.types.push_back(sphere_type(0.5 * q * 0.25e-6));
      }
      order.push_back(it->second);
    }
  } else if (sp.kind == Spec::Clumps3) {
    for (double r : {10e-6, 14e-6}) {
      ClumpType t;
      t.shape = make_clump_template({{{-r, 0, 0}, r}, {{0, 0, 0}, r}, {{r, 0, 0}, r}}, "trimer", 200);
      m.types.push_back(t);
    }
    for (int i = 0; i < sp.n; ++i) order.push_back(static_cast<int>(rng() % 2));
  } else {
    const std::string path = std::string(SPREADLAB_SOURCE_DIR) + "/assets/shapes/shapes.json";
    const powder::ShapeSet shapes = powder::load_shapes(path);
    const auto pop = powder::sample_powder(sp.n, powder::Psd::paper(), shapes, 20261213);
    std::map<std::pair<int, int>, ClumpTemplate> units;
    for (const auto& c : pop) {
      const auto key = std::make_pair(c.cls, c.shape);
      if (!units.count(key))
        units[key] = make_clump_template(powder::scaled_spheres(shapes, c.cls, c.shape, 1.0), "", 200);
      ClumpType t;
      t.shape = powder::scale_template(units[key], c.d_a);
      t.shape.size_class = c.cls;
      order.push_back(static_cast<int>(m.types.size()));
      m.types.push_back(std::move(t));
    }
  }
}

Model model_for(const Spec& sp, double e_factor, double g_factor, double restitution,
                std::vector<int>* order) {
  Model m;
  m.materials.push_back(steel(e_factor, restitution));
  m.law = contact::make_law({"jkr", "viscoelastic_e", "mindlin", "none", {}});
  std::vector<int> ord;
  make_types(sp, m, ord);
  if (order) *order = ord;
  double vol = 0;
  for (int t : ord) vol += m.types[static_cast<size_t>(t)].shape.volume;
  const double L = vol / (kPhi * kWidth * kDepth);
  m.domain.periodic_y = true;
  m.domain.width = kWidth;
  m.domain.x_min = 0;
  m.domain.x_max = L;
  m.planes.push_back({{0, 0, 0}, {0, 0, 1}, 0});
  m.planes.push_back({{0, 0, 0}, {1, 0, 0}, 0});
  m.planes.push_back({{L, 0, 0}, {-1, 0, 0}, 0});
  m.stepping.gravity = {0, 0, -9.81 * g_factor};
  m.stepping.max_speed = 20;
  m.stepping.dt = e_factor == 1 ? 1e-8 : 0.2 * rayleigh_time(10e-6, m.materials[0]);
  return m;
}

std::string cache_file(const std::string& dir, const std::string& name) {
  return dir + "/" + name + "-v" + std::to_string(kGenVersion) + ".state";
}

double mean_v2(const State& s) {
  double v2 = 0;
  for (const Vec3& v : s.vel) v2 += norm2(v);
  return s.vel.empty() ? 0 : v2 / static_cast<double>(s.vel.size());
}

void say(void (*log)(const char*), const char* fmt, double a = 0, double b = 0, double c = 0) {
  if (!log) return;
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  log(buf);
}

}  // namespace

std::vector<std::string> scene_names() {
  return {"spheres-1k", "spheres-5k", "spheres-20k", "spheres-100k", "clumps-3", "clumps-paper-lite"};
}

Model bench_model(const std::string& name) { return model_for(parse(name), 1, 1, 0.64, nullptr); }

std::string default_cache_dir() {
  if (const char* p = std::getenv("SPREADLAB_BENCH_CACHE"); p && *p) return p;
  if (const char* p = std::getenv("XDG_CACHE_HOME"); p && *p) return std::string(p) + "/spreadlab/bench";
  if (const char* p = std::getenv("HOME"); p && *p) return std::string(p) + "/.cache/spreadlab/bench";
  return ".spreadlab-bench-cache";
}

BenchWorld make_bench_world(const std::string& name, const std::string& cache_dir,
                            void (*log)(const char*)) {
  const Spec sp = parse(name);
  BenchWorld out;
  out.name = name;
  out.world = std::make_unique<World>(bench_model(name));
  if (!cache_dir.empty()) {
    out.cache_path = cache_file(cache_dir, name);
    std::ifstream f(out.cache_path, std::ios::binary);
    if (f) {
      std::stringstream ss;
      ss << f.rdbuf();
      const std::string data = ss.str();
      try {
        State st;
        size_t pos = 0;
        read_state(data, pos, st, out.cache_path);
        if (st.n_clumps() == static_cast<size_t>(sp.kind == Spec::Spheres ? sp.n : sp.n)) {
          out.world->state() = std::move(st);
          // the state holds the forces of its positions: recomputing them (prepare) would
          // warm-start the JKR roots from other values and change the last bits, so that a
          // cached bed would step differently from the freshly settled one
          out.world->set_ready();
          out.from_cache = true;
          return out;
        }
      } catch (const InputError&) {
        // stale or corrupt: settle again
      }
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  // insertion: a cubic lattice (spacing = largest clump diameter + 1 um) above the floor
  std::vector<int> order;
  Model soft = model_for(sp, 0.01, 50, 0.3, &order);
  double dmax = 0;
  for (const auto& t : soft.types) dmax = std::max(dmax, 2 * t.shape.bounding_radius);
  const double a = dmax + 1e-6;
  const int nx = std::max(1, static_cast<int>(soft.domain.x_max / a));
  const int ny = std::max(1, static_cast<int>(kWidth / a));
  std::vector<std::unique_ptr<World>> stages;
  auto w = std::make_unique<World>(soft);
  std::mt19937_64 rng(42);
  auto uni = [&]() { return powder::uniform01(rng) - 0.5; };
  for (size_t k = 0; k < order.size(); ++k) {
    const int ix = static_cast<int>(k % nx), iy = static_cast<int>((k / nx) % ny),
              iz = static_cast<int>(k / (static_cast<size_t>(nx) * ny));
    const Vec3 p{(ix + 0.5) * a, (iy + 0.5) * (kWidth / ny), 0.5 * a + iz * a};
    const Quat q = normalized(Quat{uni(), uni(), uni(), uni()});
    w->add_clump(order[k], p + Vec3{0.5e-6 * uni(), 0.5e-6 * uni(), 0}, q,
                 {0.05 * uni(), 0.05 * uni(), -0.2});
  }
  // stage 1: 100x softer, 50 g, strong damping, until the bed is quiet
  int64_t steps = 0;
  for (int chunk = 0; chunk < 100; ++chunk) {
    w->run(500);
    steps += 500;
    const double v = std::sqrt(mean_v2(w->state()));
    if (chunk % 5 == 4) say(log, "settle (soft): %.0f steps, rms speed %.3g m/s", double(steps), v);
    if (chunk >= 6 && v < 2e-3) break;
  }
  // stage 2: 10x softer, 5 g; stage 3: full stiffness, 1 g
  const double ef[2] = {0.1, 1.0}, gf[2] = {5, 1};
  const int nsteps[2] = {3000, 3000};
  for (int st = 0; st < 2; ++st) {
    auto w2 = std::make_unique<World>(model_for(sp, ef[st], gf[st], st == 0 ? 0.3 : 0.64, nullptr));
    w2->state() = w->state();
    w2->invalidate();
    w = std::move(w2);
    w->run(nsteps[st]);
    say(log, "settle (E x %.2g): %.0f steps, rms speed %.3g m/s", ef[st], double(nsteps[st]),
        std::sqrt(mean_v2(w->state())));
  }
  w->state().time = 0;
  w->state().step = 0;
  out.world = std::move(w);
  out.settle_wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!cache_dir.empty()) {
    make_dirs(cache_dir);
    std::string data;
    write_state(out.world->state(), data);
    write_file_atomic(out.cache_path, data);
  }
  return out;
}

MemoryBreakdown memory_breakdown(const World& w) {
  const State& s = w.state();
  MemoryBreakdown b;
  auto cap = [](const auto& v) { return static_cast<double>(v.capacity() * sizeof(v[0])); };
  b.clumps = cap(s.clump_type) + cap(s.clump_first_sphere) + cap(s.pos) + cap(s.quat) + cap(s.vel) +
             cap(s.angmom) + cap(s.omega) + cap(s.force) + cap(s.torque) + cap(s.clump_contact);
  b.spheres = cap(s.sphere_clump) + cap(s.sphere_radius) + cap(s.sphere_pos) + cap(s.sphere_offset) +
              cap(s.sphere_force) + cap(s.sphere_torque) + cap(s.nb.start) + cap(s.nb.rev_start) + cap(s.nb.ref_pos) +
              cap(s.nb.near_walls);
  b.wall_contacts = cap(s.walls.block) + cap(s.walls.key) + cap(s.walls.hist) + cap(s.walls.roll) +
                    cap(s.walls.free_blocks);
  b.pair_list = cap(s.nb.j) + cap(s.nb.slots.of) + cap(s.nb.slots.hist) + cap(s.nb.slots.f) + cap(s.nb.slots.tj) +
                cap(s.nb.slots.free) + cap(s.nb.roll) + cap(s.nb.touching) + cap(s.nb.rev_k) +
                cap(s.nb.rev_of) + cap(s.nb.rev_slot) + cap(w.close_list().k);
  b.spheres += cap(w.close_list().start) + cap(w.close_list().offset);
  for (const auto& t : w.model().types)
    b.types += static_cast<double>(sizeof(t) + t.shape.centres.capacity() * sizeof(Vec3) +
                                   t.shape.radii.capacity() * sizeof(double));
  const double ns = static_cast<double>(std::max<size_t>(s.n_spheres(), 1));
  b.clumps /= ns; b.spheres /= ns; b.wall_contacts /= ns; b.pair_list /= ns; b.types /= ns;
  return b;
}

double bytes_per_sphere(const World& w) {
  const MemoryBreakdown b = memory_breakdown(w);
  return w.state().n_spheres() ? b.total() : 0.0;
}

std::string lammps_data(const World& w, bool molecular) {
  const State& s = w.state();
  const Model& m = w.model();
  std::ostringstream o;
  o.precision(17);
  double zmax = 0;
  for (const Vec3& p : s.sphere_pos) zmax = std::max(zmax, p.z);
  o << "spreadlab bench system (SI units), " << s.n_spheres() << " spheres in " << s.n_clumps()
    << " clumps\n\n"
    << s.n_spheres() << " atoms\n1 atom types\n\n"
    << "0 " << m.domain.x_max << " xlo xhi\n0 " << m.domain.width << " ylo yhi\n0 "
    << std::max(2e-3, 2 * zmax) << " zlo zhi\n\nAtoms # "
    << (molecular ? "hybrid sphere molecular" : "sphere") << "\n\n";
  const double W = m.domain.width;
  for (size_t i = 0; i < s.n_spheres(); ++i) {
    Vec3 p = s.sphere_pos[i];
    // image flag: a clump across the periodic side keeps its spheres together (fix rigid/small
    // unwraps a body's atoms with them)
    const long image_y = static_cast<long>(std::floor(p.y / W));
    p.y -= W * static_cast<double>(image_y);
    const double rho = m.materials[0].rho;
    if (molecular) {
      // clumps: the spheres' density is set so that each clump has its union's mass
      const int c = s.sphere_clump[i];
      const ClumpType& t = m.types[static_cast<size_t>(s.clump_type[c])];
      double vsum = 0;
      for (double r : t.shape.radii) vsum += 4.0 / 3.0 * std::numbers::pi * r * r * r;
      o << i + 1 << " 1 " << p.x << " " << p.y << " " << p.z << " " << 2 * s.sphere_radius[i] << " "
        << rho * t.shape.volume / vsum << " " << c + 1 << " 0 " << image_y << " 0\n";
    } else {
      o << i + 1 << " 1 " << 2 * s.sphere_radius[i] << " " << rho << " " << p.x << " " << p.y
        << " " << p.z << "\n";
    }
  }
  return o.str();
}

}  // namespace spreadlab::bench
