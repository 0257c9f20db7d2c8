// Walls (engine/core/walls.h):
// - the rough base (cylinders along y, radius Rc, pitch 2 Rc, tops at z = 0): a frictionless
//   sphere resting in a groove sits at the analytic height. Its centre is at distance
//   D = Rc + r - d from both neighbouring cylinder axes, at height h = sqrt(D^2 - (p/2)^2)
//   above them, and the two contact forces balance the weight, 2 F(d) h / D = m g, with the
//   Hertz force of a sphere on a cylinder F = (4/3) E* sqrt(R_e) d^1.5, R_e the geometric mean
//   of the principal radii of relative curvature, r Rc / (r + Rc) across and r along the axis
//   (Johnson 1985, sec. 4.2). Tolerance: 1 % of the elastic sink d h/d(d) below the rigid height.
// - the blade, a box moving in +x at its speed, pushes spheres ahead of it and lets none
//   through (the gap under it is smaller than the spheres).
// - walls_near, the walls a sphere may touch before the next list build: no hit of a wall it
//   says is far, for any sphere and blade moves within the margins; the force stage that skips
//   the far walls steps a scene of spheres falling on the base and pushed by the blade to the
//   bits of the one that looks at every wall for every sphere.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include <random>

#include "engine/contact/registry.h"
#include "engine/core/hash.h"
#include "engine/core/walls.h"
#include "engine/core/world.h"

using namespace spreadlab;

namespace {

constexpr double kRc = 22.5e-6, kPitch = 45e-6;

Model base_model(double r, double friction, double e = 0.3) {
  Model m;
  Material mat;
  mat.friction = friction;
  mat.restitution = e;
  m.materials.push_back(mat);
  m.law = contact::make_law({});
  ClumpType t;
  t.shape = make_clump_template({{{0, 0, 0}, r}});
  m.types.push_back(t);
  m.base.enabled = true;
  m.base.radius = kRc;
  m.base.pitch = kPitch;
  m.base.z_axis = -kRc;
  m.base.x_first = 0;
  m.base.count = 20;
  m.stepping.dt = 0.2 * rayleigh_time(std::min(r, 10e-6), mat);
  m.stepping.gravity = {0, 0, -9.81};
  return m;
}

class BaseRest : public ::testing::TestWithParam<double> {};  // sphere radius

TEST_P(BaseRest, SphereInCylinderGrooveSitsAtAnalyticHeightWithin1PercentOfElasticSink) {
  const double r = GetParam();
  Model m = base_model(r, 0.0);
  const Material mat = m.materials[0];
  const double Estar = 1.0 / (2 * (1 - mat.nu * mat.nu) / mat.E);
  const double mass = mat.rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double Re = std::sqrt(r * kRc / (r + kRc) * r);
  auto height = [&](double d) {
    const double D = kRc + r - d;
    return std::sqrt(D * D - 0.25 * kPitch * kPitch);
  };
  auto excess = [&](double d) {  // vertical force of both contacts minus the weight
    const double D = kRc + r - d;
    return 2 * (4.0 / 3.0) * Estar * std::sqrt(Re) * std::pow(d, 1.5) * height(d) / D - mass * 9.81;
  };
  double lo = 0, hi = 1e-3 * r;
  for (int it = 0; it < 200; ++it) (excess(0.5 * (lo + hi)) < 0 ? lo : hi) = 0.5 * (lo + hi);
  const double d_an = 0.5 * (lo + hi);
  const double z_rigid = -kRc + height(0), z_an = -kRc + height(d_an);
  const double sink = z_rigid - z_an;

  World w(std::move(m));
  const double x_groove = 7.5 * kPitch;  // midway between cylinders 7 and 8
  w.add_clump(0, {x_groove, 0, z_rigid});
  w.run(20000);
  const Vec3 p = w.state().pos[0];
  std::printf("base r = %.3g um: z = %.9g um, analytic %.9g um (rigid %.9g um, sink %.3g nm), "
              "error %.3f %% of the sink (tol 1 %%)\n",
              r * 1e6, p.z * 1e6, z_an * 1e6, z_rigid * 1e6, sink * 1e9, 100 * (p.z - z_an) / sink);
  EXPECT_LT(std::abs(p.z - z_an), 0.01 * sink);
  EXPECT_NEAR(p.x, x_groove, 0.01 * sink);
  EXPECT_LT(norm(w.state().vel[0]), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Radius, BaseRest, ::testing::Values(10e-6, 30e-6),
                         [](const auto& info) {
                           char name[16];
                           std::snprintf(name, sizeof name, "r%dum",
                                         static_cast<int>(info.param * 1e6 + 0.5));
                           return std::string(name);
                         });

// With friction, a sphere set on the flank of a cylinder rolls into the groove beside it: it ends
// touching the base, low in the groove (z = r would be on top of a cylinder). Gravity 1000 m/s^2
// so that it gets there in 40000 steps (at 9.81 m/s^2 a 10 um roll takes ~1e5 steps more).
TEST(Walls, SphereOnCylinderFlankRollsIntoTheGroove) {
  const double r = 10e-6;
  Model m = base_model(r, 0.5);
  m.stepping.gravity = {0, 0, -1000};
  World w(std::move(m));
  const double phi = 0.3;  // rad from the top of cylinder 5, towards +x
  w.add_clump(0, {5 * kPitch + (kRc + r) * std::sin(phi), 0, -kRc + (kRc + r) * std::cos(phi)});
  w.run(40000);
  const Vec3 p = w.state().pos[0];
  const double k = (p.x - 0.5 * kPitch) / kPitch;  // grooves at half-integer pitch
  EXPECT_NEAR(k, 5.0, 0.05);  // the groove between cylinders 5 and 6
  EXPECT_LT(p.z, 0.2 * r);
  EXPECT_NE(w.state().walls.key_of(0, 0), 0u);
}

// The blade pushes a row of spheres lying on a floor (plane z = 0, friction 0.5), its lower edge
// at 0.3 r, below their centres: none passes under it, every sphere stays ahead of the front
// face (to within a contact overlap), and every sphere the blade has reached moves on at least
// at the blade speed. (With the edge above a sphere's centre but below its top, or a sphere in
// a groove of the rough base, the sphere is wedged between the edge and the base and a rigid
// blade at constant speed squeezes it through: a jam, not a test of the wall.)
TEST(Walls, MovingBladePushesSpheresAndLetsNoneThrough) {
  const double r = 10e-6, U = 0.2;
  Model m = base_model(r, 0.5);
  m.base.enabled = false;
  m.planes.push_back({{0, 0, 0}, {0, 0, 1}, 0});
  m.blade.enabled = true;
  m.blade.thickness = 100e-6;
  m.blade.height = 200e-6;
  m.domain.periodic_y = true;
  m.domain.width = 60e-6;
  World w(std::move(m));
  State& s = w.state();
  s.blade.x_front = 0;
  s.blade.z_edge = 0.3 * r;
  s.blade.target_z_edge = 0.3 * r;
  s.blade.speed = U;
  const int n = 5;
  std::vector<double> x_start;
  for (int k = 0; k < n; ++k) {
    x_start.push_back((2 + 3 * k) * r);
    w.add_clump(0, {x_start.back(), 30e-6, r});
  }
  const int steps = 40000;
  double worst_behind = 0;  // m, largest penetration of a sphere centre behind front + r
  for (int k = 0; k < steps; ++k) {
    w.step();
    if (k % 20 == 0)
      for (size_t c = 0; c < s.n_clumps(); ++c)
        worst_behind = std::max(worst_behind, s.blade.x_front + r - s.pos[c].x);
  }
  const double t = w.state().time;
  EXPECT_NEAR(s.blade.x_front, U * t, 1e-12);
  int reached = 0;
  for (size_t c = 0; c < s.n_clumps(); ++c) {
    EXPECT_GT(s.pos[c].x, s.blade.x_front) << "sphere " << c << " got through";
    if (x_start[c] < s.blade.x_front + r) {
      ++reached;
      EXPECT_GT(s.vel[c].x, 0.99 * U) << "sphere " << c << " not pushed";
    }
  }
  std::printf("blade: moved %.3g um, %d spheres passed by its front, largest penetration behind "
              "the front face %.3g um (tol 0.1 r)\n",
              s.blade.x_front * 1e6, reached, worst_behind * 1e6);
  EXPECT_GE(reached, 3);
  EXPECT_LT(worst_behind, 0.1 * r);
}

// The lower edge moves towards its target height at the lift speed and stops there.
TEST(Walls, BladeEdgeMovesToTargetAtLiftSpeed) {
  Model m = base_model(10e-6, 0.5);
  m.blade.enabled = true;
  World w(std::move(m));
  w.add_clump(0, {5 * kPitch, 0, 1e-3});
  w.state().blade.lift_speed = 0.1;
  w.post_blade_gap(20e-6);
  const double dt = w.model().stepping.dt;
  w.step();
  EXPECT_NEAR(w.state().blade.z_edge, 0.1 * dt, 1e-15);
  EXPECT_NEAR(w.state().blade.vz, 0.1, 1e-12);
  w.run(static_cast<int64_t>(20e-6 / (0.1 * dt)) + 10);
  EXPECT_DOUBLE_EQ(w.state().blade.z_edge, 20e-6);
  EXPECT_EQ(w.state().blade.vz, 0.0);
}

// for_wall_hits skips the base for a sphere higher above the axes than reach + Rc, and the root
// of a squared distance clearly beyond it (session 15): the hits must be those of the plain rule
// (a hit when sqrt(dx^2 + dz^2) < reach + Rc), overlap and normal bit for bit, also for spheres
// within a few ulps of the boundary, above the axes, beside them and over the gaps.
TEST(Walls, BaseShortcutsGiveTheHitsOfThePlainDistanceRule) {
  const double r = 10e-6;
  const Model m = base_model(r, 0.5);
  const double range = 1e-7, reach_c = r + range + kRc;
  BladeState blade;
  int hits = 0, near_boundary = 0;
  for (int i = 0; i < 4000; ++i) {
    // even i: a grid from below the axes to well above reach; odd i: at distance reach + Rc from
    // an axis (to a few ulps or 1e-10 of it), at angles from beside it to straight above it
    Vec3 p;
    if (i % 2 == 0) {
      p = {3 * kPitch + (i % 97) * (kPitch / 96.0), 0, m.base.z_axis - kRc + (i % 41) * (1.5 * reach_c / 40.0)};
    } else {
      const double th = (i % 91) * (std::numbers::pi / 180.0) + (i % 3 == 0 ? 0.0 : 0.5 * std::numbers::pi - 1e-3);
      double d = reach_c;
      for (int u = 0; u < (i / 2) % 4; ++u) d = std::nextafter(d, (i / 8) % 2 ? 1.0 : 0.0);
      if ((i / 2) % 9 == 0) d = reach_c * (1 + 1e-10 * ((i / 18) % 2 ? 1 : -1));
      const double ax = m.base.x_first + 5 * m.base.pitch;
      p = {(i % 3 == 0 && (i % 91) == 90) ? ax : ax + d * std::cos(th), 0, m.base.z_axis + d * std::sin(th)};
    }
    std::vector<std::pair<uint32_t, double>> got, want;
    for_wall_hits(m, blade, p, r, range, [&](const WallHit& w) { got.push_back({w.key, w.overlap}); });
    const long k0 = static_cast<long>(std::floor((p.x - m.base.x_first) / m.base.pitch));
    for (long k = k0; k <= k0 + 1; ++k) {
      if (k < 0 || k >= m.base.count) continue;
      const double ex = p.x - (m.base.x_first + k * m.base.pitch), ez = p.z - m.base.z_axis;
      const double d = std::sqrt(ex * ex + ez * ez);
      if (std::abs(d - reach_c) < 1e-9 * reach_c) ++near_boundary;
      if (d >= r + range + kRc || d <= 0) continue;
      want.push_back({wall_key(kWallBase, static_cast<uint32_t>(k)), r + kRc - d});
    }
    ASSERT_EQ(got, want) << "sphere at x = " << p.x << ", z = " << p.z;
    hits += static_cast<int>(got.size());
  }
  std::printf("base shortcut: %d hits over 4000 positions, %d within 1e-9 of the boundary\n", hits, near_boundary);
  EXPECT_GT(hits, 1000);
  EXPECT_GT(near_boundary, 100);
}

// walls_near(p0, blade0) against for_wall_hits(p0 + move, blade0 + blade move): a base, plane or
// blade hit after moves within the margins (the sphere's below `margin`, the sphere's and the
// blade's together below `blade_margin`) must have its bit set. The spheres are drawn in a band
// a few margins wide around each wall's reach, the moves mostly near their bound, so that the
// test fails if a margin is taken smaller (checked with half of it and without the rounding
// factor's margin halved).
TEST(Walls, WallsNearMissesNoHitAfterMovesWithinTheMargins) {
  const double r = 10e-6, range = 2e-8, margin = 4e-6, blade_margin = 2 * margin;
  Model m = base_model(r, 0.5);
  m.planes.push_back({{0, 0, 0}, {1, 0, 0}, 0});                 // end wall at x = 0
  m.planes.push_back({{20 * kPitch, 0, 0}, {-1, 0, 0}, 0});      // and at x = L
  m.blade.enabled = true;
  m.blade.thickness = 50e-6;
  m.blade.height = 100e-6;
  m.domain.periodic_y = true;
  m.domain.width = 100e-6;
  std::mt19937_64 rng(5);
  auto uni = [&]() { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };  // [0, 1)
  auto ball = [&](double len) {  // a vector of length len, random direction
    Vec3 v;
    do v = {2 * uni() - 1, 2 * uni() - 1, 2 * uni() - 1};
    while (norm2(v) > 1 || norm2(v) < 1e-6);
    return (len / norm(v)) * v;
  };
  int checked = 0, far_then_hit_unmoved = 0, clear_near_boundary = 0, violations = 0;
  for (int i = 0; i < 200000; ++i) {
    BladeState b0;
    b0.x_front = 8 * kPitch;
    b0.z_edge = 20e-6;
    const int wall = i % 4;  // draw near: 0 the base, 1 the end wall at 0, 2 at L, 3 the blade
    const double band = (r + range + 2.5 * blade_margin) * uni();
    Vec3 p0;
    if (wall == 0) p0 = {kPitch * 20 * uni(), 50e-6 * uni(), band};
    else if (wall == 1) p0 = {band, 50e-6 * uni(), 200e-6 * uni()};
    else if (wall == 2) p0 = {20 * kPitch - band, 50e-6 * uni(), 200e-6 * uni()};
    else {
      // beside a face or a corner of the blade's box
      const double x0 = b0.x_front - m.blade.thickness, x1 = b0.x_front, z0 = b0.z_edge, z1 = z0 + m.blade.height;
      const Vec3 c{x0 + (x1 - x0) * uni(), 0, z0 + (z1 - z0) * uni()};
      const int face = static_cast<int>(rng() % 6);
      p0 = c;
      if (face == 0) p0.x = x1 + band;
      else if (face == 1) p0.x = x0 - band;
      else if (face == 2) p0.z = z0 - band;
      else if (face == 3) p0.z = z1 + band;
      else {  // a corner
        const double th = 2 * std::numbers::pi * uni();
        p0 = {(face == 4 ? x1 : x0) + band * std::abs(std::cos(th)) * (face == 4 ? 1 : -1), 0, z0 - band * std::abs(std::sin(th))};
      }
      p0.y = 50e-6 * uni();
    }
    const uint8_t near = walls_near(m, b0, p0, r, range, margin, blade_margin);
    // the sphere's move: up to the margin (most near it); the blade's: up to what is left of its
    // margin, split between x and z
    const double ms = margin * (1 - std::pow(uni(), 4)) * (1 - 1e-12);
    const Vec3 move = ball(ms);
    const double left = (blade_margin - ms) * (1 - 1e-12), bx = left * uni();
    BladeState b1 = b0;
    b1.x_front += (rng() & 1 ? bx : -bx);
    b1.z_edge += (rng() & 1 ? 1 : -1) * (left - bx) * uni();
    bool unmoved_hit = false;
    for_wall_hits(m, b0, p0, r, range, [&](const WallHit&) { unmoved_hit = true; });
    for_wall_hits(m, b1, p0 + move, r, range, [&](const WallHit& w) {
      const uint32_t id = (w.key - 1) >> 24;
      const uint8_t bit = id == kWallBlade ? kNearBlade : kNearStatic;
      if (!(near & bit) && violations++ == 0)
        ADD_FAILURE() << "case " << i << ": wall " << id << " hit after moves within the margins, at p0 = (" << p0.x
                      << ", " << p0.z << ")";
      ++checked;
      far_then_hit_unmoved += !unmoved_hit;
    });
    // a clear bit within half a margin of its boundary: the draws reach the edge of the rule
    if (wall == 3 && !(near & kNearBlade) && band < r + range + 1.5 * blade_margin) ++clear_near_boundary;
    if (wall < 3 && !(near & kNearStatic) && band < r + range + 1.5 * margin) ++clear_near_boundary;
  }
  std::printf("walls_near: %d hits after the moves checked (%d not hits before them), %d clear bits within "
              "half a margin of the rule's boundary\n", checked, far_then_hit_unmoved, clear_near_boundary);
  EXPECT_EQ(violations, 0);
  EXPECT_GT(checked, 10000);
  EXPECT_GT(far_then_hit_unmoved, 1000);
  EXPECT_GT(clear_near_boundary, 1000);
}

// Spheres falling on the rough base beside end walls, pushed by the blade, stepped with the
// force stage skipping the walls the list build found far (NeighbourList::near_walls) and with
// the marks dropped before every step (every sphere looks at every wall): the same bits. The
// blade comes from afar, fast (2 m/s: a skin in ~100 steps, while the slowly falling spheres
// rebuild the list more rarely), so the gather's rule for a blade that has moved a skin since
// the build is needed too. Fails when walls_near's
// margins are taken too small (checked: without them) and without that rule (checked).
TEST(Walls, SkippingTheFarWallsKeepsTheBits) {
  const double r = 10e-6;
  int blade_moved = 0;  // steps whose gather looked at the blade for all: it had moved a skin
  auto run = [&](bool marks, int* far_seen) {
    Model m = base_model(r, 0.5);
    m.planes.push_back({{0, 0, 0}, {1, 0, 0}, 0});
    m.planes.push_back({{20 * kPitch, 0, 0}, {-1, 0, 0}, 0});
    m.blade.enabled = true;
    m.blade.thickness = 40e-6;
    m.blade.height = 150e-6;
    m.domain.periodic_y = true;
    m.domain.width = 60e-6;
    m.stepping.parallel_min_spheres = 0;
    World w(std::move(m));
    State& s = w.state();
    s.blade.x_front = -200e-6;  // behind the end wall at x = 0 (it passes through it), reaching the spheres after ~5,000 steps
    s.blade.z_edge = s.blade.target_z_edge = 15e-6;
    s.blade.speed = 2.0;
    std::mt19937_64 rng(3);
    auto uni = [&]() { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
    for (int k = 0; k < 120; ++k)  // a jittered lattice over the base, its ends next to the end walls
      w.add_clump(0, {1.2 * r + (k % 30) * 30e-6 + 3e-6 * uni(), 15e-6 + 30e-6 * ((k / 30) % 2) + 3e-6 * uni(),
                      30e-6 + 30e-6 * (k / 60) + 3e-6 * uni()});
    for (size_t c = 0; c < s.n_clumps(); ++c) s.vel[c] = {0.1 * (uni() - 0.5), 0, -0.1 * uni()};
    w.prepare();
    for (int k = 0; k < 9000; ++k) {
      if (!marks) s.nb.near_walls.clear();
      w.step();
      if (marks && s.nb.near_walls.size() == s.n_spheres()) {
        for (uint8_t n : s.nb.near_walls) *far_seen += n == 0;
        blade_moved += std::abs(s.blade.x_front - s.nb.blade_x_at_build) >= w.model().stepping.skin;
      }
    }
    return state_hash(s);
  };
  int far_seen = 0, unused = 0;
  const uint64_t with_marks = run(true, &far_seen), without = run(false, &unused);
  std::printf("far walls skipped %d times (sphere-steps), the blade a skin from its place at the build on %d "
              "steps; hashes %016llx, %016llx\n", far_seen, blade_moved,
              static_cast<unsigned long long>(with_marks), static_cast<unsigned long long>(without));
  EXPECT_GT(far_seen, 100000);
  EXPECT_GT(blade_moved, 100);
  EXPECT_EQ(with_marks, without);
}

}  // namespace
