#include "engine/record/lammps.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "engine/record/session.h"
#include "engine/util/atomic_file.h"
#include "engine/util/errors.h"

namespace spreadlab::record {

namespace fs = std::filesystem;

double tsuji_alpha(double e) {
  return 1.2728 - 4.2783 * e + 11.087 * e * e - 22.348 * std::pow(e, 3) + 27.467 * std::pow(e, 4) -
         18.022 * std::pow(e, 5) + 4.8218 * std::pow(e, 6);
}

double tsuji_restitution_for_edem(double beta) {
  const double target = std::sqrt(5.0) * std::abs(beta);
  double lo = 0, hi = 1;  // alpha decreases from 1.27 at e = 0 to ~0 at e = 1
  if (target >= tsuji_alpha(0)) return 0;
  if (target <= tsuji_alpha(1)) return 1;
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    (tsuji_alpha(mid) > target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

namespace {

std::string g(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

Quat conj(const Quat& q) { return {q.w, -q.x, -q.y, -q.z}; }

// World-frame inertia tensor R diag(I) R^T: xx yy zz xy xz yz.
void world_inertia(const Quat& q, const Vec3& I, double out[6]) {
  const Vec3 ex = rotate(q, {1, 0, 0}), ey = rotate(q, {0, 1, 0}), ez = rotate(q, {0, 0, 1});
  auto comp = [&](int a, int b) {
    auto c = [](const Vec3& v, int k) { return k == 0 ? v.x : k == 1 ? v.y : v.z; };
    return I.x * c(ex, a) * c(ex, b) + I.y * c(ey, a) * c(ey, b) + I.z * c(ez, a) * c(ez, b);
  };
  out[0] = comp(0, 0), out[1] = comp(1, 1), out[2] = comp(2, 2), out[3] = comp(0, 1), out[4] = comp(0, 2), out[5] = comp(1, 2);
}

// One granular model line (pair_coeff or wall) for a spreadlab pair.
std::string granular_model(const std::string& normal, const Material& mat, const contact::PairParams& p, double e_l,
                           double xgt, bool rolling, double kroll, double groll) {
  std::string s = normal == "jkr" || normal == "dmt"
                      ? normal + " " + g(mat.E) + " " + g(e_l) + " " + g(mat.nu) + " " + g(p.gamma)
                      : "hertz/material " + g(mat.E) + " " + g(e_l) + " " + g(mat.nu);
  s += " damping tsuji tangential mindlin NULL " + g(xgt) + " " + g(p.mu);
  if (rolling) s += " rolling sds " + g(kroll) + " " + g(groll) + " " + g(p.mu_r);
  return s;
}

std::string find_manifest_dir(const std::string& dump_dir) {
  for (const fs::path& p : {fs::path(dump_dir), fs::path(dump_dir).parent_path()})
    if (fs::exists(p / "spreadlab-lammps.json")) return p.string();
  throw InputError(dump_dir + ": no spreadlab-lammps.json here or above (export the deck with `spreadlab export lammps`)");
}

}  // namespace

nlohmann::json export_lammps_deck(const scene::Scene& s, const std::string& dir, const LammpsExportOptions& o,
                                  const scene::ProgressFn& progress) {
  const std::string normal = s.str("contact.normal");
  if (normal != "jkr" && normal != "hertz")
    throw InputError(s.source() + ": key 'contact.normal': '" + normal + "' has no LAMMPS equivalent here (jkr, hertz)");
  if (s.num("contact.liquid_volume") > 0)
    throw InputError(s.source() + ": key 'contact.liquid_volume': capillary bridges have no LAMMPS equivalent in the deck");
  if (s.num("air.viscosity_multiplier") > 0)
    throw InputError(s.source() + ": key 'air.viscosity_multiplier': air drag (Schiller-Naumann on each clump) has no LAMMPS equivalent in the deck");
  SpreadingSession session(s, "");
  session.start(progress);  // spreadlab's poured bed (from the cache when it holds it)
  World& w = session.world();
  if (!w.ready()) w.prepare();
  const Model& m = w.model();
  const State& st = w.state();
  const scene::CaseParams& c = session.params();
  const Material& mat = m.materials[0];
  const contact::PairParams &pp = m.pair(0, 0), &pb = m.pair(0, 1), &pbl = m.pair(0, 2);
  const double dt = m.stepping.dt;
  const double e_l = tsuji_restitution_for_edem(pp.beta);
  const double xgt = pp.Estar > 0 ? std::sqrt(4 * pp.Gstar / pp.Estar) : 1.0;
  const double lift = s.num("blade.lift_speed");
  const int64_t lift_steps = static_cast<int64_t>(std::ceil(c.gap / (lift * dt) - 1e-9));
  const double t_lift = lift_steps * dt;
  const int dump_every = o.dump_every > 0 ? o.dump_every : std::max(1, static_cast<int>(std::floor(c.flow_window / dt)));
  // run to the next body dump after the blade's front reaches x_end, so the last dump holds the end state
  int64_t steps = lift_steps + static_cast<int64_t>(std::ceil((c.x_end - c.x_start) / (c.U * dt))) + 1;
  steps = (steps + dump_every - 1) / dump_every * dump_every;
  const int snap_every = std::max(1, static_cast<int>(std::llround(c.snapshot_interval / dt)));
  const double W = c.width;
  const bool rolling = pp.mu_r > 0;
  // LAMMPS's sds rolling spring is one constant: spreadlab's epsd k_r = 2.25 S_n mu_r^2 Rr^2 at
  // the overlap of a D/2 sphere resting under its weight... taken at S_n of a 1 % overlap of R = D/4.
  const double Rr = 0.25 * c.D, sn = 2 * pp.Estar * std::sqrt(Rr * 0.01 * Rr);
  const double kroll = 2.25 * sn * pp.mu_r * pp.mu_r * Rr * Rr, groll = m.rolling_eta;

  make_dirs(dir);
  make_dirs(dir + "/dump");
  // atoms and bodies
  double zmax = 0, rmax = 0, bmax = 0;
  // Single-sphere clumps are plain LAMMPS spheres (type 2, fix nve/sphere: rigid/small refuses
  // one-particle bodies; a sphere's mass and inertia are exact as it is); the others are rigid
  // bodies (type 1).
  std::vector<char> single(st.n_clumps());
  size_t n_single = 0;
  for (size_t k = 0; k < st.n_clumps(); ++k) n_single += single[k] = st.clump_first_sphere[k + 1] - st.clump_first_sphere[k] == 1;
  // Atom densities scaled per clump so that the atoms' masses add up to the union's mass:
  // fix gravity acts on atoms, and overlapping spheres would otherwise weigh too much.
  std::vector<double> vol_ratio(st.n_clumps(), 1.0);
  for (size_t k = 0; k < st.n_clumps(); ++k) {
    const ClumpTemplate& t = m.types[static_cast<size_t>(st.clump_type[k])].shape;
    double sum = 0;
    for (double r : t.radii) sum += 4.0 / 3.0 * M_PI * r * r * r;
    if (!single[k] && sum > 0) vol_ratio[k] = t.volume / sum;
  }
  std::string atoms, mols, vels;
  atoms.reserve(st.n_spheres() * 120);
  for (size_t i = 0; i < st.n_spheres(); ++i) {
    const Vec3 p = st.sphere_pos[i];
    const size_t k = static_cast<size_t>(st.sphere_clump[i]);
    const double iy = std::floor(p.y / W);
    zmax = std::max(zmax, p.z);
    rmax = std::max(rmax, st.sphere_radius[i]);
    atoms += std::to_string(i + 1) + (single[k] ? " 2 " : " 1 ") + g(2 * st.sphere_radius[i]) + " " + g(mat.rho * vol_ratio[k]) + " " +
             g(p.x) + " " + g(p.y - iy * W) + " " + g(p.z) + " 0 " + std::to_string(static_cast<long>(iy)) + " 0\n";
    mols += std::to_string(i + 1) + " " + std::to_string(k + 1) + "\n";
    const Vec3 wv = st.omega[k], off = p - st.pos[k];
    const Vec3 v = st.vel[k] + Vec3{wv.y * off.z - wv.z * off.y, wv.z * off.x - wv.x * off.z, wv.x * off.y - wv.y * off.x};
    vels += std::to_string(i + 1) + " " + g(v.x) + " " + g(v.y) + " " + g(v.z) + " " + g(wv.x) + " " + g(wv.y) + " " + g(wv.z) + "\n";
  }
  std::string bodies = std::to_string(st.n_clumps() - n_single) + "\n";
  for (size_t k = 0; k < st.n_clumps(); ++k) {
    if (single[k]) continue;
    const ClumpType& t = m.types[static_cast<size_t>(st.clump_type[k])];
    bmax = std::max(bmax, t.shape.bounding_radius);
    double I[6];
    world_inertia(st.quat[k], t.inertia, I);
    const Vec3 p = st.pos[k], v = st.vel[k], L = st.angmom[k];
    const double iy = std::floor(p.y / W);
    bodies += std::to_string(k + 1) + " " + g(t.mass) + " " + g(p.x) + " " + g(p.y - iy * W) + " " + g(p.z);
    for (double x : I) {
      bodies += ' ';
      bodies += g(x);
    }
    bodies += " " + g(v.x) + " " + g(v.y) + " " + g(v.z) + " " + g(L.x) + " " + g(L.y) + " " + g(L.z) + " 0 " +
              std::to_string(static_cast<long>(iy)) + " 0\n";
  }
  const double zlo = m.base.z_axis - m.base.radius;
  const double zhi = std::max(zmax + 4 * rmax, c.gap + c.blade_height) + 2 * c.D;
  std::string data = "spreadlab bed of " + s.source() + " (spreadlab export lammps)\n\n";
  data += std::to_string(st.n_spheres()) + " atoms\n2 atom types\n\n";
  data += "0 " + g(c.length) + " xlo xhi\n0 " + g(W) + " ylo yhi\n" + g(zlo) + " " + g(zhi) + " zlo zhi\n\n";
  data += "Atoms # sphere\n\n" + atoms + "\nVelocities\n\n" + vels + "\nMolecules\n\n" + mols;
  write_file_atomic(dir + "/data.spreadlab", data);
  write_file_atomic(dir + "/bodies.spreadlab", bodies);

  const double skin = m.stepping.skin > 0 ? m.stepping.skin : 0.4 * m.min_sphere_radius();
  const std::string pair_model = granular_model(normal, mat, pp, e_l, xgt, rolling, kroll, groll);
  // Walls (base, ends, blade) with DMT adhesion instead of JKR: in LAMMPS 29Sep2021 the wall's
  // JKR keeps a contact down to FixWallGran::pulloff_distance(), which takes the particle radius
  // for R and cbrt(9 pi gamma R / 4E) (R, not R^2) for the pull-off contact radius; in SI units
  // that range reaches past the turning point of the JKR overlap-radius relation, where its
  // force is inf - inf = NaN (the "Non-numeric atom coords"). DMT (Hertz - 4 pi gamma R* while
  // overlapping) has no negative-overlap branch and is stable.
  const std::string wall_normal = normal == "jkr" ? "dmt" : normal;
  const std::string base_model = granular_model(wall_normal, mat, pb, e_l, xgt, rolling, kroll, groll);
  const std::string blade_model = granular_model(wall_normal, mat, pbl, e_l, xgt, rolling, kroll, groll);
  std::string in;
  in += "# LAMMPS deck of " + s.source() + ", written by `spreadlab export lammps` (docs/lammps.md).\n";
  in += "# Run: cd DIR && mpirun -np N lmp -in in.spreadlab   then: spreadlab import lammps DIR --scene SCENE --out RUNDIR\n";
  in += "# Needs the GRANULAR and RIGID packages (Debian's lammps). SI units. The bed is spreadlab's poured bed at t = 0\n";
  in += "# (blade down at x_front = " + g(c.x_start) + " m); the deck lifts the blade to the gap at the lift speed, then\n";
  in += "# moves it at U until its front reaches x_end, as spreadlab's SpreadingSession does.\n";
  in += "# Differences from spreadlab's model (see docs/lammps.md):\n";
  in += "#  - damping: LAMMPS 'tsuji' with e' = " + g(e_l) + " (not e = " + g(mat.restitution) +
        "): alpha(e') sqrt(m* k_n) = EDEM's 2 sqrt(5/6) |beta(e)| sqrt(S_n m*),\n";
  in += "#    so the normal damping coefficient is the same function of overlap; tangential damping = " + g(xgt) +
        " x normal = sqrt(S_t/S_n)\n";
  if (normal == "jkr")
    in += "#  - walls (base, ends, blade): DMT (Hertz - 4 pi gamma R*, only while overlapping), not JKR: this LAMMPS's wall\n"
          "#    JKR goes NaN in SI units (its pull-off range uses R instead of R^2); so the walls hold less than in spreadlab\n";
  in += "#  - JKR: LAMMPS's Coulomb limit uses |F_JKR + 2 F_pulloff|; bonds of the bed at negative overlap are not\n";
  in += "#    carried over (LAMMPS starts without contact history: tangential springs of the bed start at zero)\n";
  in += "#  - base: the cylinders as regions (outside of each); LAMMPS takes the wall's curvature radius R_c, R* = r R_c/(r+R_c);\n";
  in += "#    spreadlab uses the geometric mean of the principal radii, sqrt(r R_c/(r+R_c) r)\n";
  in += "#  - blade: a block region moving with the variables bx, bz (fix wall/gran/region); edges as in spreadlab\n";
  in += "#  - rigid bodies: fix rigid/small (Richardson quaternion); spreadlab: velocity Verlet + its own rotation step;\n";
  in += "#    mass, centre of mass and inertia of the union from spreadlab (infile); gravity acts on the atoms, whose\n";
  in += "#    densities are scaled per clump to add up to the union's mass (a tiny gravity torque remains where the\n";
  in += "#    atoms' mass centre is not the union's)\n";
  if (rolling) in += "#  - rolling: sds with one constant k_roll = " + g(kroll) + " N m/rad; spreadlab's epsd scales it per contact\n";
  in += "units si\natom_style sphere\natom_modify map array\nboundary f p fm\nnewton off\n";
  in += "# ranks split along y (periodic, uniform): the load stays balanced while the heap moves along x. For a\n";
  in += "# large plate, e.g. `processors * * 1` with `fix balance ... shift x ...`\n";
  in += "processors 1 * 1\n";
  in += "comm_modify vel yes cutoff " + g(2 * bmax + 2 * rmax + skin) + "\n";
  in += "fix prop all property/atom mol ghost yes\n";
  in += "read_data data.spreadlab fix prop NULL Molecules\n";
  in += "pair_style granular\n";
  in += "pair_coeff * * " + pair_model + "\n";
  in += "neighbor " + g(skin) + " bin\nneigh_modify delay 0 every 1 check yes exclude molecule/intra all\n";
  in += "timestep " + g(dt) + "\n";
  in += "fix grav all gravity 9.81 vector 0 0 -1\n";
  in += "group clumps type 1\ngroup free type 2\n";
  in += "fix bodies clumps rigid/small molecule infile bodies.spreadlab\n";
  if (n_single) in += "fix free free nve/sphere\n";
  in += "# the rough base: cylinders along y, diameter " + g(2 * m.base.radius) + " m, tops at z = 0. The space above them\n";
  in += "# is the intersection of the cylinders' outsides, not `union ... side out`: LAMMPS's RegUnion::surface_exterior\n";
  in += "# (this version) overwrites each contact's distance r with its varflag (0), so every base contact is at r = 0.\n";
  in += "# Cost: one contact test per atom per cylinder (~85 % of this deck's run time at 24 cylinders); dynamic groups\n";
  in += "# per band of cylinders would cut it, but wall/gran/region refuses dynamic groups.\n";
  std::string names;
  for (int k = 0; k < m.base.count; ++k) {
    in += "region c" + std::to_string(k) + " cylinder y " + g(m.base.x_first + k * m.base.pitch) + " " + g(m.base.z_axis) +
          " " + g(m.base.radius) + " EDGE EDGE side out\n";
    names += " c" + std::to_string(k);
  }
  in += "region base intersect " + std::to_string(m.base.count) + names + "\n";
  in += "fix base all wall/gran/region granular " + base_model + " region base\n";
  in += "fix ends all wall/gran granular " + base_model + " xplane 0.0 " + g(c.length) + "\n";
  in += "# the blade: lift at " + g(lift) + " m/s to the gap " + g(c.gap) + " m (" + std::to_string(lift_steps) +
        " steps), then +x at U = " + g(c.U) + " m/s\n";
  in += "variable tlift equal " + g(t_lift) + "\n";
  in += "variable bz equal (time<v_tlift)*" + g(lift) + "*time+(time>=v_tlift)*" + g(c.gap) + "\n";
  in += "variable bx equal " + g(c.U) + "*(time>v_tlift)*(time-v_tlift)\n";
  in += "region blade block " + g(c.x_start - c.blade_thickness) + " " + g(c.x_start) + " EDGE EDGE 0 " + g(c.blade_height) +
        " side out move v_bx NULL v_bz units box\n";
  in += "fix blade all wall/gran/region granular " + blade_model + " region blade\n";
  in += "# outputs: bodies every " + std::to_string(dump_every) + " steps (the flow window), atoms every " +
        std::to_string(snap_every) + " steps (the snapshot interval), the blade\n";
  in += "compute rl clumps rigid/local bodies mol xu yu zu vx vy vz omegax omegay omegaz quatw quati quatj quatk\n";
  in += "dump bodies all local " + std::to_string(dump_every) + " dump/bodies.*.txt";
  for (int k = 1; k <= 14; ++k) in += " c_rl[" + std::to_string(k) + "]";
  in += "\ndump_modify bodies format float %.12g\n";
  in += "dump singles free custom " + std::to_string(dump_every) + " dump/singles.*.txt mol xu yu zu vx vy vz omegax omegay omegaz\n";
  in += "dump_modify singles sort id format float %.12g\n";
  in += "dump atoms all custom " + std::to_string(snap_every) + " dump/atoms.*.txt id mol x y z vx vy vz radius\n";
  in += "fix blade_out all print " + std::to_string(dump_every) + " \"$(step) $(time:%.15g) $(v_bx:%.15g) $(v_bz:%.15g)\" file blade.txt screen no\n";
  in += "thermo_style custom step time cpu\nthermo " + std::to_string(std::max<int64_t>(1, steps / 20)) + "\n";
  in += "run " + std::to_string(steps) + "\n";
  write_file_atomic(dir + "/in.spreadlab", in);
  write_file_atomic(dir + "/scene.toml", s.to_toml(scene::derived_comments(c)));

  nlohmann::json man = {{"scene_hash", s.hash_of({""})}, {"scene", s.source()},   {"clumps", st.n_clumps()},
                        {"spheres", st.n_spheres()},     {"single_sphere_clumps", n_single}, {"dt", dt},               {"steps", steps},
                        {"dump_every", dump_every},      {"snapshot_every", snap_every}, {"lift_steps", lift_steps},
                        {"x_start", c.x_start},          {"gap", c.gap},           {"speed", c.U},
                        {"tsuji_restitution", e_l},      {"tangential_damping_ratio", xgt}};
  write_file_atomic(dir + "/spreadlab-lammps.json", man.dump(1) + "\n");
  return man;
}

namespace {

struct BodyRow {
  double x[3], v[3], w[3], q[4];
};

// A dump of the deck: `local` (rigid/local: mol xu yu zu vx vy vz omegax..z quatw..k, 14
// columns) or `custom` (the free spheres: mol xu yu zu vx vy vz omegax..z, 10 columns). Rows
// go to rows[mol - 1]; `want` flags the molecules expected.
int64_t read_dump(const std::string& path, const std::vector<char>& want, std::vector<BodyRow>& rows, bool with_quat) {
  std::ifstream f(path);
  if (!f) throw InputError(path + ": cannot read");
  std::string line;
  int64_t step = -1;
  size_t count = 0, n_want = 0;
  for (char c : want) n_want += c != 0;
  while (std::getline(f, line)) {
    if (line.rfind("ITEM: TIMESTEP", 0) == 0) {
      f >> step;
    } else if (line.rfind("ITEM: NUMBER OF", 0) == 0) {
      f >> count;
    } else if (line.rfind("ITEM: ENTRIES", 0) == 0 || line.rfind("ITEM: ATOMS", 0) == 0) {
      break;
    }
  }
  if (step < 0 || count != n_want)
    throw InputError(path + ": expected " + std::to_string(n_want) + " rows, found " + std::to_string(count));
  std::vector<char> seen(want.size(), 0);
  for (size_t k = 0; k < count; ++k) {
    double mol;
    BodyRow r{};
    r.q[0] = 1;
    bool ok = static_cast<bool>(f >> mol >> r.x[0] >> r.x[1] >> r.x[2] >> r.v[0] >> r.v[1] >> r.v[2] >> r.w[0] >> r.w[1] >> r.w[2]);
    if (ok && with_quat) ok = static_cast<bool>(f >> r.q[0] >> r.q[1] >> r.q[2] >> r.q[3]);
    if (!ok) throw InputError(path + ": row " + std::to_string(k + 1) + ": expected " + (with_quat ? "14" : "10") + " numbers");
    const long id = std::lround(mol) - 1;
    if (id < 0 || static_cast<size_t>(id) >= want.size() || !want[static_cast<size_t>(id)] || seen[static_cast<size_t>(id)])
      throw InputError(path + ": row " + std::to_string(k + 1) + ": unexpected or repeated molecule id");
    seen[static_cast<size_t>(id)] = 1;
    rows[static_cast<size_t>(id)] = r;
  }
  return step;
}

}  // namespace

nlohmann::json import_lammps_run(const scene::Scene& s, const std::string& dump_dir, const std::string& out_dir) {
  const std::string deck = find_manifest_dir(dump_dir);
  const std::string man_path = deck + "/spreadlab-lammps.json";
  nlohmann::json man;
  try {
    std::ifstream f(man_path);
    man = nlohmann::json::parse(f);
  } catch (const std::exception& e) {
    throw InputError(man_path + ": not readable: " + e.what());
  }
  if (man.value("scene_hash", "") != s.hash_of({""}))
    throw InputError(man_path + ": the deck was exported from another scene (or other --set values) than " + s.source());
  // the dumps, by step
  std::map<int64_t, std::string> dumps;
  for (const auto& e : fs::directory_iterator(deck + "/dump")) {
    const std::string n = e.path().filename().string();
    if (n.rfind("bodies.", 0) != 0 || n.size() < 12) continue;
    try {
      dumps[std::stoll(n.substr(7))] = e.path().string();
    } catch (const std::exception&) {
    }
  }
  if (dumps.empty() || dumps.begin()->first != 0) throw InputError(deck + "/dump: no bodies.0.txt (run the deck first)");
  std::map<int64_t, std::array<double, 3>> blade;  // step -> time, bx, bz
  {
    std::ifstream f(deck + "/blade.txt");
    if (!f) throw InputError(deck + "/blade.txt: cannot read (run the deck first)");
    std::string line;
    while (std::getline(f, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream in(line);
      int64_t step;
      double t, bx, bz;
      if (in >> step >> t >> bx >> bz) blade[step] = {t, bx, bz};
    }
  }
  SpreadingSession session(s, out_dir);
  session.start();  // the same bed as the export (spreadlab's cache), hence the same clump types and poses
  World& w = session.world();
  State& st = w.state();
  const Model& m = w.model();
  const size_t n = st.n_clumps();
  if (n != man.value("clumps", size_t{0})) throw InputError(man_path + ": clump count differs from the scene's bed");
  const double gap = session.params().gap, x_start = man.at("x_start").get<double>(), U = man.at("speed").get<double>();
  const double dt = m.stepping.dt;
  session.begin_external(nlohmann::json{{"from", "lammps"}});
  // body frames: LAMMPS diagonalises the inertia itself, so q_spreadlab = q_lammps * (q_lammps(0)^-1 q_spreadlab(0))
  std::vector<char> is_single(n), is_body(n);
  size_t n_single = 0;
  for (size_t k = 0; k < n; ++k) {
    is_single[k] = st.clump_first_sphere[k + 1] - st.clump_first_sphere[k] == 1;
    is_body[k] = !is_single[k];
    n_single += is_single[k];
  }
  std::vector<BodyRow> rows(n);
  auto read_step = [&](int64_t step, const std::string& path) {
    read_dump(path, is_body, rows, true);
    if (n_single) read_dump(deck + "/dump/singles." + std::to_string(step) + ".txt", is_single, rows, false);
  };
  read_step(0, dumps.begin()->second);
  std::vector<Quat> frame(n);
  for (size_t k = 0; k < n; ++k)  // free spheres: rows[k].q = 1, their orientation stays the bed's
    frame[k] = normalized(conj(Quat{rows[k].q[0], rows[k].q[1], rows[k].q[2], rows[k].q[3]}) * st.quat[k]);
  int64_t last = 0;
  double prev_bz = 0;
  for (const auto& [step, path] : dumps) {
    if (step > 0) read_step(step, path);
    const auto b = blade.find(step);
    if (b == blade.end()) throw InputError(deck + "/blade.txt: no blade position at step " + std::to_string(step));
    st.time = step * dt;
    st.step = step;
    for (size_t k = 0; k < n; ++k) {
      const BodyRow& r = rows[k];
      st.pos[k] = {r.x[0], r.x[1], r.x[2]};
      st.vel[k] = {r.v[0], r.v[1], r.v[2]};
      st.omega[k] = {r.w[0], r.w[1], r.w[2]};
      st.quat[k] = normalized(Quat{r.q[0], r.q[1], r.q[2], r.q[3]} * frame[k]);
      const Vec3 I = m.types[static_cast<size_t>(st.clump_type[k])].inertia;
      const Vec3 wb = rotate_inv(st.quat[k], st.omega[k]);
      st.angmom[k] = rotate(st.quat[k], Vec3{I.x * wb.x, I.y * wb.y, I.z * wb.z});
    }
    const double bx = b->second[1], bz = b->second[2];
    st.blade.x_front = x_start + bx;
    st.blade.z_edge = std::abs(bz - gap) <= 1e-9 * gap ? gap : bz;
    st.blade.speed = bx > 0 ? U : 0;
    st.blade.vz = step > last ? (bz - prev_bz) / ((step - last) * dt) : 0.0;
    prev_bz = bz;
    last = step;
    session.observe();
  }
  nlohmann::json sum = session.finish(0, last);
  sum["engine"] = "lammps";
  sum["lammps"] = {{"deck", fs::absolute(deck).string()}, {"dumps", dumps.size()}, {"dump_every", man.value("dump_every", 0)},
                   {"tsuji_restitution", man.value("tsuji_restitution", 0.0)}};
  sum["state_hash_note"] = "hash of the imported final state (LAMMPS), not comparable with spreadlab runs";
  // LAMMPS's own wall time, from its log
  std::ifstream lf(deck + "/log.lammps");
  std::string line;
  while (lf && std::getline(lf, line))
    if (line.rfind("Total wall time:", 0) == 0) {
      int h = 0, mi = 0, se = 0;
      if (std::sscanf(line.c_str(), "Total wall time: %d:%d:%d", &h, &mi, &se) == 3) sum["wall_seconds"] = h * 3600.0 + mi * 60.0 + se;
    }
  write_file_atomic(out_dir + "/summary.json", sum.dump(2) + "\n");
  return sum;
}

}  // namespace spreadlab::record
