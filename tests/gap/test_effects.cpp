// The candidate effects (engine/gap/effects.cpp): the registry, and each effect's physics
// through the scene -> Model path (the effect sets its keys, build_model turns them into
// materials/law/pair parameters) and the engine's kernels or World:
// - capillary: force vs separation = Willett et al. (2000) closed form, zero beyond the rupture
//   distance (1 + theta/2) V^(1/3);
// - rolling_resistance: a sphere rolling on a plane decelerates by a = (5/7) mu_r g (the constant
//   rolling torque mu_r R F_n of the cdt model; epsd in steady rolling too);
// - cohesion: the JKR pull-off force is 3 pi gamma R* and scales with the multiplier;
// - base_friction: a sphere sliding on the base material decelerates by mu_base g;
// - fines: the sampled number fraction of fines;
// - stiffness: the Hertz contact time scales as E^(-2/5) (and matches Hertz's 2.87 formula);
// - sphericity: "spheres" gives one volume-equivalent sphere per clump;
// - air_drag: the viscosity multiplier switches on the drag body force with mu = multiplier x
//   air.viscosity; a clump of the case falls at its Stokes-Schiller-Naumann terminal velocity
//   (the kernel's own tests are tests/body/); the bed is poured through that air.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include "engine/contact/evaluate.h"
#include "engine/contact/registry.h"
#include "engine/core/world.h"
#include "engine/gap/effects.h"
#include "engine/scene/bed.h"
#include "engine/scene/spreading_case.h"
#include "engine/util/errors.h"

using namespace spreadlab;

namespace {

scene::Scene ci() {
  scene::Scene s = scene::Scene::load(std::string(SPREADLAB_SOURCE_DIR) + "/assets/scenes/ci.toml");
  s.set_value("powder.clumps", 3LL, "test");
  return s;
}

Model case_model(const scene::Scene& s) {
  Model m = scene::build_model(s, scene::sample_case_powder(s));
  m.finalize();
  return m;
}

const gap::Effect& effect(const char* n) {
  const gap::Effect* e = gap::find_effect(n);
  EXPECT_NE(e, nullptr) << n;
  return *e;
}

// A one-sphere model with the case's materials, law and overrides; a plane z = 0 of material
// plane_mat; gravity on.
Model sphere_on_plane(const Model& cm, double r, int plane_mat, double dt) {
  Model m;
  m.materials = cm.materials;
  m.law = cm.law;
  m.liquid_volume = cm.liquid_volume;
  m.friction_overrides = cm.friction_overrides;
  m.rolling_eta = cm.rolling_eta;
  ClumpType t;
  t.shape = make_clump_template({{{0, 0, 0}, r}});
  m.types.push_back(t);
  m.planes.push_back({{0, 0, 0}, {0, 0, 1}, plane_mat});
  m.stepping.dt = dt;
  m.stepping.gravity = {0, 0, -9.81};
  m.stepping.max_speed = 100;
  return m;
}

// Static Hertz overlap of a sphere resting on a plane of the same elastic constants.
double rest_overlap(const Material& a, const Material& b, double r) {
  const double Es = 1.0 / ((1 - a.nu * a.nu) / a.E + (1 - b.nu * b.nu) / b.E);
  const double w = a.rho * 4.0 / 3.0 * std::numbers::pi * r * r * r * 9.81;
  return std::pow(w / (4.0 / 3.0 * Es * std::sqrt(r)), 2.0 / 3.0);
}

}  // namespace

TEST(EffectRegistry, AtLeastSixEffectsEachWithValidKeysOffValueRangeAndAGridThroughTheBaseline) {
  const auto& all = gap::effects();
  EXPECT_GE(all.size(), 6u);
  std::set<std::string> names;
  const scene::Scene base = ci();
  for (const auto& e : all) {
    EXPECT_TRUE(names.insert(e.name).second) << e.name;
    for (const auto& k : e.keys) EXPECT_NE(scene::find_key(k), nullptr) << e.name << " " << k;
    EXPECT_LE(e.lo, e.hi);
    EXPECT_TRUE(e.off >= e.lo && e.off <= e.hi) << e.name;
    const auto g = e.grid(base, 2);
    EXPECT_GE(g.size(), 2u) << e.name;
    const double b = e.baseline(base);
    bool has = false;
    for (double v : g) has |= std::abs(v - b) < 1e-9 * std::max(1.0, std::abs(b));
    EXPECT_TRUE(has || e.discrete) << e.name;
    // applying the baseline strength leaves the scene's hash unchanged (base friction: -1
    // means "material.friction", so the key changes while the physics does not)
    if (e.name != "base_friction") {
      EXPECT_EQ(gap::with_effect(base, e, b).hash_of({""}), base.hash_of({""})) << e.name;
    }
  }
  // an effect that is off (baseline at the range end) is simulated halfway as well as at the far end
  const gap::Effect* rr = gap::find_effect("rolling_resistance");
  ASSERT_NE(rr, nullptr);
  const auto gr = rr->grid(base, 2);
  ASSERT_EQ(gr.size(), 3u);
  EXPECT_DOUBLE_EQ(gr[0], rr->baseline(base));
  EXPECT_NEAR(gr[1], 0.5 * (gr[0] + rr->hi), 1e-12);
  EXPECT_DOUBLE_EQ(gr[2], rr->hi);
  // an effect with the baseline inside the range: the near end, the baseline, and the points
  // to the far end evenly (cohesion, log: 0.5 | 1, sqrt(8), 8)
  const gap::Effect* co = gap::find_effect("cohesion");
  const auto gc = co->grid(base, 2);
  ASSERT_EQ(gc.size(), 4u);
  EXPECT_NEAR(gc[0], co->lo, 1e-12);
  EXPECT_NEAR(gc[1], co->baseline(base), 1e-12);
  EXPECT_NEAR(gc[2], std::sqrt(co->baseline(base) * co->hi), 1e-9);
  EXPECT_NEAR(gc[3], co->hi, 1e-9);
  EXPECT_THROW(gap::parse_effect_list("cohesion,drag"), InputError);
  EXPECT_EQ(gap::parse_effect_list("cohesion,fines").size(), 2u);
}

TEST(EffectCapillary, ForceVsSeparationFollowsWillettAndRupturesAtTheLianDistance) {
  scene::Scene s = ci();
  s.set("contact.normal=hertz");
  const double V = 1e-17;
  s = gap::with_effect(s, effect("capillary"), V);
  const Model m = case_model(s);
  ASSERT_EQ(m.law.extras.size(), 1u);
  const auto& p = m.pair(0, 0);
  EXPECT_DOUBLE_EQ(p.liquid_volume, V);
  const double R = 10e-6, Rs = R / 2;
  contact::History h;
  contact::Geom g;
  g.Rstar = Rs;
  g.mstar = 1e-10;
  g.n = {1, 0, 0};
  g.dt = 1e-8;
  Vec3 F, M;
  g.overlap = 1e-9;  // touch: the bridge forms
  ASSERT_TRUE(contact::evaluate(m.law, p, g, R, h, F, M));
  const double srup = (1 + 0.5 * p.contact_angle) * std::cbrt(V);
  for (double f : {0.0, 0.1, 0.3, 0.6, 0.9, 0.99}) {
    g.overlap = -f * srup;
    ASSERT_TRUE(contact::evaluate(m.law, p, g, R, h, F, M)) << f;
    const double sh = f * srup * std::sqrt(Rs / V);
    const double willett = 2 * std::numbers::pi * Rs * p.liquid_tension * std::cos(p.contact_angle) /
                           (1 + 1.05 * sh + 2.5 * sh * sh);
    EXPECT_NEAR(-F.x, willett, 1e-9 * willett) << "s/s_rup = " << f;
  }
  g.overlap = -1.01 * srup;
  EXPECT_FALSE(contact::evaluate(m.law, p, g, R, h, F, M));
  EXPECT_EQ(F.x, 0.0);
  g.overlap = -0.5 * srup;  // ruptured: no force until the spheres touch again
  EXPECT_FALSE(contact::evaluate(m.law, p, g, R, h, F, M));
  EXPECT_GE(m.interaction_range, srup * 0.999);
}

class EffectRolling : public ::testing::TestWithParam<const char*> {};

TEST_P(EffectRolling, RollingSphereOnAPlaneDeceleratesByFiveSeventhsMuRG) {
  for (double mur : {0.0, 0.1, 0.2}) {
    scene::Scene s = ci();
    s.set("contact.normal=hertz");
    s.set(std::string("contact.rolling=") + GetParam());
    s = gap::with_effect(s, effect("rolling_resistance"), mur);
    const Model cm = case_model(s);
    const double r = 15e-6;
    const double dt = 0.1 * rayleigh_time(r, cm.materials[0]);
    World w(sphere_on_plane(cm, r, 0, dt));
    const double v0 = 0.01;
    w.add_clump(0, {0, 0, r - rest_overlap(cm.materials[0], cm.materials[0], r)}, {}, {v0, 0, 0}, {0, v0 / r, 0});
    const double T1 = 2e-4, T2 = 2.2e-3;  // skip the start, then measure
    const long n1 = std::lround(T1 / dt), n2 = std::lround(T2 / dt);
    w.run(n1);
    const double va = w.state().vel[0].x;
    w.run(n2 - n1);
    const double vb = w.state().vel[0].x;
    const double a = (va - vb) / ((n2 - n1) * dt);
    const double expect = 5.0 / 7.0 * mur * 9.81;
    EXPECT_NEAR(a, expect, 0.08 * expect + 0.01) << GetParam() << " mu_r " << mur;
  }
}
INSTANTIATE_TEST_SUITE_P(Models, EffectRolling, ::testing::Values("cdt", "epsd"));

TEST(EffectCohesion, JkrPullOffIsThreePiGammaRstarAndScalesWithTheMultiplier) {
  double pull[2] = {0, 0};
  const double mult[2] = {1.0, 4.0};
  for (int k = 0; k < 2; ++k) {
    const scene::Scene s = gap::with_effect(ci(), effect("cohesion"), mult[k]);
    const Model m = case_model(s);
    const auto& p = m.pair(0, 0);
    const double gamma_expect = s.num("material.gamma_measured") *
                                std::pow(s.num("material.E") / s.num("material.E_measured"), 0.4) * mult[k];
    EXPECT_NEAR(p.gamma, gamma_expect, 1e-12 * gamma_expect);
    contact::Geom g;
    g.Rstar = 7.5e-6;
    g.mstar = 1e-10;
    g.n = {1, 0, 0};
    contact::History h;
    double fmin = 0;
    bool broke = false;
    for (double d = 2e-8; d > -2e-6; d -= 1e-11) {  // pull apart slowly (displacement control)
      g.overlap = d;
      const auto nm = m.law.normal(p, g, h);
      if (!nm.active) {
        broke = true;
        break;
      }
      fmin = std::min(fmin, nm.fn);
    }
    ASSERT_TRUE(broke);
    pull[k] = -fmin;
    const double theory = 3 * std::numbers::pi * p.gamma * g.Rstar;
    EXPECT_NEAR(pull[k], theory, 0.01 * theory) << "multiplier " << mult[k];
  }
  EXPECT_NEAR(pull[1] / pull[0], 4.0, 0.04);
}

TEST(EffectBaseFriction, SphereSlidingOnTheBaseMaterialDeceleratesByMuBaseG) {
  for (double mu : {0.2, 0.8}) {
    scene::Scene s = ci();
    s.set("contact.normal=hertz");
    s = gap::with_effect(s, effect("base_friction"), mu);
    const Model cm = case_model(s);
    EXPECT_NEAR(cm.pair(0, 1).mu, mu, 1e-12);
    EXPECT_NEAR(cm.pair(0, 0).mu, s.num("material.friction"), 1e-12);  // particles unchanged
    const double r = 15e-6;
    const double dt = 0.1 * rayleigh_time(r, cm.materials[0]);
    World w(sphere_on_plane(cm, r, 1, dt));  // the plane is of the base's material
    const double v0 = 0.05;
    w.add_clump(0, {0, 0, r - rest_overlap(cm.materials[0], cm.materials[1], r)}, {}, {v0, 0, 0});
    const long n1 = std::lround(5e-5 / dt), n2 = std::lround(1.0e-3 / dt);
    w.run(n1);
    const double va = w.state().vel[0].x;
    w.run(n2 - n1);
    const double vb = w.state().vel[0].x;
    ASSERT_GT(vb, 5.0 / 7.0 * v0);  // still sliding
    const double a = (va - vb) / ((n2 - n1) * dt);
    EXPECT_NEAR(a, mu * 9.81, 0.05 * mu * 9.81) << "mu_base " << mu;
  }
}

TEST(EffectAirDrag, MultiplierSwitchesOnTheDragOfScaledViscosityAndAClumpFallsAtItsTerminalVelocity) {
  const scene::Scene off = ci();
  EXPECT_TRUE(case_model(off).body_forces.empty());  // the paper's vacuum
  const scene::Scene s = gap::with_effect(off, effect("air_drag"), 1.5);
  const Model cm = case_model(s);
  ASSERT_EQ(cm.body_forces.size(), 1u);
  EXPECT_EQ(cm.body_forces[0].name, "air_drag");
  EXPECT_NEAR(cm.air.viscosity, 1.5 * 1.8e-5, 1e-18);
  EXPECT_NEAR(cm.air.density, 1.2, 1e-12);
  // the bed is poured through the air: its cache key changes with the drag on, and only then
  // with the air's keys (beds made without drag keep their key)
  EXPECT_NE(scene::bed_cache_key(off), scene::bed_cache_key(s));
  scene::Scene off2 = off;
  off2.set("air.density=2.0");
  EXPECT_EQ(scene::bed_cache_key(off), scene::bed_cache_key(off2));
  // the case's first clump in free fall (no walls): m g = 3 pi mu d_v v (1 + 0.15 Re^0.687)
  Model m = cm;
  m.types.resize(1);
  m.planes.clear();
  m.base.enabled = false;
  m.blade.enabled = false;
  m.domain.periodic_y = false;
  for (auto& mat : m.materials) mat.E = 1e2;  // no contact: soft, so that dt ~ tau / 200 passes the Rayleigh check
  m.finalize();
  const double d = m.types[0].d_v, mass = m.types[0].mass, mu = m.air.viscosity;
  double lo = 0, hi = 10;
  for (int i = 0; i < 200; ++i) {
    const double v = 0.5 * (lo + hi), re = 1.2 * v * d / mu;
    (3 * std::numbers::pi * mu * d * v * (1 + 0.15 * std::pow(re, 0.687)) > mass * 9.81 ? hi : lo) = v;
  }
  const double vt = 0.5 * (lo + hi), tau = vt / 9.81;
  m.stepping.dt = tau / 200;
  World w(m);
  w.add_clump(0, {0, 0, 0});
  w.run(std::lround(10 * tau / m.stepping.dt));
  EXPECT_NEAR(-w.state().vel[0].z, vt, 2e-3 * vt) << "d_v " << d;
}

TEST(EffectFines, SampledNumberFractionOfFinesMatchesTheStrength) {
  for (double f : {0.0, 0.2}) {
    scene::Scene s = gap::with_effect(ci(), effect("fines"), f);
    s.set_value("powder.clumps", 4000LL, "test");
    const auto p = scene::sample_case_powder(s);
    int fines = 0;
    for (const auto& c : p.clumps) {
      if (c.size_class == 4) {
        ++fines;
        EXPECT_LT(c.d_a, 15e-6 + 1e-12);
      }
    }
    const double frac = static_cast<double>(fines) / p.clumps.size();
    const double sd = std::sqrt(std::max(f * (1 - f), 1e-6) / p.clumps.size());
    EXPECT_NEAR(frac, f, 4 * sd) << f;
  }
}

TEST(EffectStiffness, HertzContactTimeScalesAsEToTheMinusTwoFifths) {
  double tc[2] = {0, 0};
  const double mult[2] = {1.0, 4.0};
  for (int k = 0; k < 2; ++k) {
    scene::Scene s = ci();
    s.set("contact.normal=hertz");
    s.set("contact.damping=none");
    s = gap::with_effect(s, effect("stiffness"), mult[k]);
    const Model cm = case_model(s);
    EXPECT_NEAR(cm.materials[0].E, 2.1e7 * mult[k], 1e-6 * 2.1e7 * mult[k]);
    const double r = 15e-6, v = 0.1;
    Model m = sphere_on_plane(cm, r, 0, 1e-9);
    m.stepping.gravity = {0, 0, 0};
    World w(std::move(m));
    w.add_clump(0, {0, 0, r + 1e-9}, {}, {0, 0, -v});
    bool touched = false;
    for (long i = 0; i < 400000; ++i) {
      w.step();
      const double f = norm(w.state().sphere_force[0]);
      if (f > 0) {
        touched = true;
        tc[k] += 1e-9;
      } else if (touched) {
        break;
      }
    }
    const Material& a = cm.materials[0];
    const double Es = a.E / (2 * (1 - a.nu * a.nu));
    const double mass = a.rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    const double hertz = 2.868 * std::pow(mass * mass / (r * Es * Es * v), 0.2);
    EXPECT_NEAR(tc[k], hertz, 0.02 * hertz) << "E x " << mult[k];
  }
  EXPECT_NEAR(tc[1] / tc[0], std::pow(4.0, -0.4), 0.01);
}

TEST(EffectSphericity, SpheresModeGivesOneVolumeEquivalentSpherePerClump) {
  scene::Scene s = ci();
  s.set_value("powder.clumps", 200LL, "test");
  const auto clumps = scene::sample_case_powder(gap::with_effect(s, effect("sphericity"), 1.0));
  const auto spheres = scene::sample_case_powder(gap::with_effect(s, effect("sphericity"), 0.0));
  ASSERT_EQ(clumps.clumps.size(), spheres.clumps.size());
  int multi = 0;
  std::vector<double> unit_volume;
  for (const auto& u : clumps.unit_shapes) unit_volume.push_back(make_clump_template(u).volume);
  for (size_t i = 0; i < clumps.clumps.size(); ++i) {
    EXPECT_EQ(spheres.clumps[i].shape, 0);  // unit shape 0 = the sphere
    const double vc = unit_volume[static_cast<size_t>(clumps.clumps[i].shape)] * std::pow(clumps.clumps[i].scale, 3);
    const double vs = std::numbers::pi / 6 * std::pow(spheres.clumps[i].scale, 3);
    EXPECT_NEAR(vs / vc, 1.0, 0.02) << i;
    multi += clumps.unit_shapes.at(static_cast<size_t>(clumps.clumps[i].shape)).size() > 1;
  }
  EXPECT_GT(multi, 0);
}

TEST(EffectRegistry, DefaultCandidatesLeaveOutCapillaryWhichStaysAvailableByName) {
  const auto def = gap::parse_effect_list("");
  const auto all = gap::parse_effect_list("all");
  EXPECT_EQ(all.size(), gap::effects().size());
  EXPECT_EQ(def.size() + 1, all.size());
  for (const auto* e : def) EXPECT_NE(e->name, "capillary");
  ASSERT_EQ(gap::parse_effect_list("capillary").size(), 1u);
  EXPECT_FALSE(gap::parse_effect_list("capillary")[0]->default_candidate);
}
