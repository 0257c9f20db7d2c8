// The scene schema: every key a scene file may hold, with default, range and comment.
// Defaults are the paper's (Nan et al. 2018, physics.md); "(assumed)" marks values the paper
// does not give. Names are fixed where interfaces.md fixes them (blade.gap_over_D,
// blade.speed, run.seed).
#include <limits>

#include "engine/scene/scene.h"

namespace spreadlab::scene {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

KeySpec D(const char* k, double def, double lo, double hi, const char* doc) {
  return {k, Kind::Double, def, lo, hi, {}, doc};
}
KeySpec I(const char* k, long long def, double lo, double hi, const char* doc) {
  return {k, Kind::Int, def, lo, hi, {}, doc};
}
KeySpec B(const char* k, bool def, const char* doc) { return {k, Kind::Bool, def, 0, 1, {}, doc}; }
KeySpec S(const char* k, const char* def, std::vector<std::string> choices, const char* doc) {
  return {k, Kind::String, std::string(def), 0, 0, std::move(choices), doc};
}
KeySpec A(const char* k, std::vector<double> def, double lo, double hi, const char* doc) {
  return {k, Kind::DoubleArray, std::move(def), lo, hi, {}, doc};
}
// a neutral key (KeySpec::neutral): speed only, left out of the hashes
KeySpec N(KeySpec k) {
  k.neutral = true;
  return k;
}
}  // namespace

const std::vector<KeySpec>& schema() {
  static const std::vector<KeySpec> s = {
      // --- powder
      D("powder.D", 45e-6, 1e-7, 1e-2, "m, length scale D = D90 by number (projected-area diameter)"),
      I("powder.clumps", 16000, 1, 5e6, "number of clumps in the poured heap"),
      S("powder.shape", "clumps", {"clumps", "spheres"},
        "\"clumps\": the multi-sphere templates; \"spheres\": each replaced by its volume-equivalent sphere"),
      S("powder.shapes_file", "assets/shapes/shapes.json", {},
        "shape templates (relative paths: to the scene file, then to the source tree)"),
      A("powder.psd_um", {15, 20, 32, 45, 55}, 0.1, 1e4,
        "um, knots of the number CDF of projected-area diameter (assumed piecewise linear)"),
      A("powder.psd_cdf", {0, 0.10, 0.50, 0.90, 1.00}, 0, 1, "cumulative number fraction at each knot"),
      D("powder.fines_fraction", 0.0, 0, 0.9,
        "number fraction of extra fines below 15 um that imaging missed (sim-to-real effect; 0 = off)"),
      // --- material (particles)
      D("material.E_measured", 211e9, 1e5, 1e13, "Pa, measured Young's modulus (nanoindentation)"),
      D("material.gamma_measured", 9e-3, 0, 10, "J/m^2, measured surface energy (drop test + JKR)"),
      D("material.E", 2.1e9, 1e5, 1e13, "Pa, Young's modulus used in the simulation (scaled)"),
      B("material.scale_gamma", true,
        "derive gamma = gamma_measured (E / E_measured)^(2/5) (paper Eq. 4); false: gamma = gamma_measured"),
      D("material.cohesion_multiplier", 1.0, 0, 100, "multiplies the (scaled) surface energy (sim-to-real effect)"),
      D("material.nu", 0.3, 0, 0.499, "Poisson's ratio"),
      D("material.density", 7980, 1, 1e5, "kg/m^3"),
      D("material.restitution", 0.64, 0.01, 1, "coefficient of restitution"),
      D("material.friction", 0.5, 0, 10, "sliding friction coefficient"),
      D("material.rolling_friction", 0.0, 0, 1, "rolling friction coefficient mu_r (assumed 0: the paper has none)"),
      // --- walls
      D("walls.base_friction", -1, -1, 10, "particle-base friction; -1 = same as material.friction"),
      D("walls.blade_friction", -1, -1, 10, "particle-blade friction; -1 = same as material.friction"),
      // --- contact law
      S("contact.normal", "jkr", {"hertz", "jkr"}, "normal model (jkr = Hertz-Mindlin with JKR, as EDEM)"),
      S("contact.damping", "viscoelastic_e", {"viscoelastic_e", "none"}, "damping model"),
      S("contact.tangential", "mindlin", {"mindlin", "none"}, "tangential model"),
      S("contact.rolling", "epsd", {"none", "cdt", "epsd"},
        "rolling model, active when material.rolling_friction > 0"),
      D("contact.liquid_volume", 0.0, 0, 1e-12,
        "m^3 of liquid per contact: capillary bridges (sim-to-real effect; 0 = off)"),
      // --- air (body force on every clump; engine/body/air_drag.cpp)
      D("air.viscosity_multiplier", 0.0, 0, 100,
        "multiplies air.viscosity: drag of still air on every clump (sim-to-real effect; 0 = off, the paper's vacuum; 1 = air)"),
      D("air.viscosity", 1.8e-5, 0, 1, "Pa s, dynamic viscosity of the air (20 C)"),
      D("air.density", 1.2, 0, 1e3, "kg/m^3, air density (the Reynolds number of the drag correction)"),
      // --- geometry
      D("domain.length_over_D", 400, 10, 1e5, "domain length along x, in D"),
      D("domain.width_over_D", 10, 2, 1e4, "domain width along y (periodic), in D"),
      D("base.cylinder_diameter_over_D", 1.0, 0.1, 10, "diameter of the base cylinders (touching), in D"),
      D("blade.gap_over_D", 1.5, 0.1, 50, "gap between the blade's lower edge and the base tops, in D"),
      D("blade.speed", 0.08, 1e-5, 10, "m/s, blade speed U"),
      D("blade.thickness_over_D", 20, 0.1, 1000, "blade thickness along x, in D (assumed: not in the paper)"),
      D("blade.height_over_D", 60, 1, 1e4, "blade height above its edge, in D"),
      D("blade.start_over_D", 25, 0, 1e5, "x of the blade's front face at the start, in D"),
      D("blade.lift_speed", 0.08, 1e-5, 10, "m/s, speed at which the blade is raised to the gap"),
      // --- bed (poured heap)
      D("bed.heap_length_over_D", 40, 1, 1e5, "length along x of the pouring region in front of the blade, in D"),
      D("bed.insert_spacing", 1.05, 1.0, 3.0, "lattice spacing of insertion over the largest clump diameter"),
      D("bed.settle_ke_per_clump", 1e-16, 0, 1, "J, the bed is settled when the mean kinetic energy per clump is below this"),
      D("bed.settle_max_time", 0.1, 1e-5, 100, "s, longest settling time (simulated)"),
      D("bed.settle_soft_factor", 0.01, 1e-4, 1,
        "pre-settle with E (and gamma by Eq. 4) scaled by this factor and a larger dt, then relax at full stiffness"),
      D("bed.settle_relax_time", 2e-3, 0, 10, "s, relaxation at full stiffness after the soft pre-settle"),
      B("bed.cache", true, "reuse a settled bed with the same powder and bed parameters"),
      S("bed.cache_dir", "", {}, "bed cache folder (\"\" = $SPREADLAB_CACHE or ~/.cache/spreadlab/beds)"),
      // --- run
      I("run.seed", 1, 0, 9.2e18, "seed of the powder sampling and insertion"),
      D("run.dt_factor", 0.2, 1e-4, 1.0, "time step over the Rayleigh time of the smallest sphere"),
      D("run.layer_length_over_D", 300, 1, 1e5, "length of layer laid behind the blade, in D"),
      D("run.analysis_length_over_D", 200, 1, 1e5, "the analysed window: the last part of the layer, in D"),
      I("run.threads", 0, 0, 1024, "OpenMP threads (0 = all cores)"),
      B("run.spatial_order", false,
        "relabel the clumps along a Morton curve when the spreading starts, plain spheres first, then the multi-sphere clumps (cache locality; changes only the forces' summation order, so the last bits). Session 31 (docs/performance.md): on 2 threads the demo 5.7 % faster, paper-lite's first 20,000 steps 1-3 %; on 1 thread the demo even, paper-lite ~3 % slower: a spreading case has one clump type per clump, numbered in the settled order, and the sorted clumps read their types' templates scattered. Off by default: turning it on changes every default run's bits"),
      B("run.store_pair_torque", false,
        "no effect since session 23: the torque on the partner of each touching pair is kept in the pair's slot alone, with or without a rolling model (it kept a second copy per neighbour-list entry, the same bits); still read so that scenes that set it, and the caches keyed by a scene's hash, stay valid"),
      N(B("run.balance_threads", true,
          "move the cuts between the threads' shares of each loop of the step so that their measured times even out (as LAMMPS' balance by time): speed only, the results are the same bit for bit (tests/core/test_loop_split.cpp); false: even counts of clumps and spheres per thread")),
      N(B("run.close_list", true,
          "let the pair rows test each step only the list's entries within reach plus a close skin (a second Verlet level, rebuilt from the list, its skin adapted as it runs): speed only, the results are the same bit for bit (tests/core/test_close_list.cpp); given up by itself while it would hold most of the list (docs/performance.md, session 24)")),
      N(S("run.contact_lanes", "widest", {"widest", "avx2", "off"},
          "the vector lanes in which the sphere-sphere contacts of the JKR law are evaluated several at a time: \"widest\" = eight in AVX-512 lanes where the CPU has AVX-512, else four in AVX2 lanes; \"avx2\" = four at most; \"off\" = one at a time. Speed only: the results are the same bit for bit (tests/core/test_pair_lanes.cpp)")),
      N(D("run.skin_over_rmin", 0.4, 0.05, 10,
          "Verlet skin over the smallest sphere radius: the neighbour list holds the pairs within their contact range plus the skin and is rebuilt when the two largest moves since its build sum to it. Speed only: the results are the same bit for bit (tests/core/test_neighbours.cpp); larger, fewer rebuilds and longer lists; 0.4 to 1.2 were within 2 % of each other on the fast gap tier; the paper's full case was 3-5 % faster at 0.15, the demo 4 % slower at 0.2 (docs/performance.md, session 28)")),
      N(B("run.skin_tune", false,
          "tune the skin as the run goes, from run.skin_over_rmin within 1/8 to 4 times it, by the measured wall time per step of each list's life (as HOOMD-blue tunes its neighbour buffer; engine/core/skin_tuner.h): speed only, the results are the same bit for bit (tests/core/test_skin_tuner.cpp); only the list's rebuild steps depend on the timings")),
      D("run.max_speed_over_U", 100, 2, 1e6, "a clump faster than this x U for 1,000 steps in a row (or 10 times faster at once) is a blow-up: a clump squeezed out from under the blade may pass it briefly"),
      // --- output
      D("output.flow_window_over_t0", 0.01, 1e-4, 10, "sampling window of the mass flow through the gap, in t0 = D/U"),
      I("output.record_every", 10, 1, 1e6, "steps between recorder samples (flow crossings, profiles, wake)"),
      D("output.snapshot_interval_over_t0", 2.0, 0.01, 1e6, "simulated time between snapshots, in t0"),
      B("output.vtk", false, "also write each snapshot as ParaView .vtp"),
      D("output.checkpoint_minutes", 5, 1e-3, 1e4, "wall-clock minutes between checkpoints"),
      D("output.wake_length_over_D", 10, 0.5, 1e3, "length of the wake region behind the blade (A7), in D"),
      D("output.wake_height_over_gap", 2, 0.1, 100, "height of the wake region over the gap (A7)"),
  };
  return s;
}

const KeySpec* find_key(const std::string& key) {
  for (const auto& k : schema())
    if (k.key == key) return &k;
  return nullptr;
}

}  // namespace spreadlab::scene
