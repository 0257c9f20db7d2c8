// The integrator (engine/core/integrate.cpp) on the torque-free asymmetric rigid body:
// - kinetic energy and angular momentum are kept (relative drift < 1e-6 over 1e5 steps);
// - the Dzhanibekov effect: a spin close to the intermediate axis reverses periodically, with
//   the half-period of the Euler top's exact solution (Landau & Lifshitz, Mechanics sec. 37):
//   for M^2 > 2 E I2 the intermediate body component goes as sn(tau), tau = nu t,
//   nu = sqrt((I3 - I2)(M^2 - 2 E I1) / (I1 I2 I3)),
//   k^2 = (I2 - I1)(2 E I3 - M^2) / ((I3 - I2)(M^2 - 2 E I1)), so it changes sign every
//   2 K(k) / nu;
// - velocity Verlet: free flight and constant acceleration are exact.
#include <gtest/gtest.h>

#include <random>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <vector>

#include "engine/body/body_force.h"
#include "engine/contact/registry.h"
#include "engine/core/forces.h"
#include "engine/core/integrate.h"
#include "engine/core/world.h"

using namespace spreadlab;

namespace {

Model free_body_model(double dt) {
  Model m;
  m.materials.push_back(Material{});
  m.law = contact::make_law({});
  ClumpType t;
  // an asymmetric clump: a flat cross, long in x, shorter in y, thin in z, and an off-centre
  // satellite, so three well-separated principal moments along tilted axes
  t.shape = make_clump_template({{{0, 0, 0}, 8e-6},
                                 {{20e-6, 0, 0}, 8e-6},
                                 {{-18e-6, 0, 0}, 7e-6},
                                 {{0, 10e-6, 0}, 7e-6},
                                 {{2e-6, -9e-6, 1e-6}, 6e-6}},
                                "asym");
  m.types.push_back(t);
  m.stepping.dt = dt;
  m.stepping.gravity = {0, 0, 0};
  return m;
}

double kinetic(const World& w) {
  const State& s = w.state();
  const Vec3 I = w.model().types[0].inertia;
  const Vec3 lb = rotate_inv(s.quat[0], s.angmom[0]);
  return 0.5 * (lb.x * lb.x / I.x + lb.y * lb.y / I.y + lb.z * lb.z / I.z);
}

TEST(Integrate, TorqueFreeAsymmetricClumpKeepsEnergyAndAngularMomentumWithin1e6Over1e5Steps) {
  World w(free_body_model(1e-9));
  const Vec3 I = w.model().types[0].inertia;
  ASSERT_LT(I.x * 1.05, I.y);
  ASSERT_LT(I.y * 1.05, I.z);
  // a generic spin, 1e-4 rad per step
  w.add_clump(0, {0, 0, 0}, axis_angle(Vec3{0.6, 0, 0.8}, 0.3), {}, Vec3{3e4, -6e4, 8e4});
  const double E0 = kinetic(w);
  const Vec3 L0 = w.state().angmom[0];
  // the angular momentum recomputed from omega and the orientation (I omega in the body frame)
  auto L_from_omega = [&]() {
    const State& s = w.state();
    const Vec3 wb = rotate_inv(s.quat[0], s.omega[0]);
    return rotate(s.quat[0], Vec3{I.x * wb.x, I.y * wb.y, I.z * wb.z});
  };
  double worst_E = 0, worst_L = 0;
  for (int k = 0; k < 100000; ++k) {
    w.step();
    if (k % 100 == 99) {
      worst_E = std::max(worst_E, std::abs(kinetic(w) / E0 - 1));
      // also 1/2 omega.L, the energy as the integrator's omega sees it
      worst_E = std::max(worst_E, std::abs(0.5 * dot(w.state().omega[0], w.state().angmom[0]) / E0 - 1));
      worst_L = std::max(worst_L, norm(L_from_omega() - L0) / norm(L0));
    }
  }
  std::printf("torque-free: max relative energy error %.3e, angular momentum %.3e (tol 1e-6)\n",
              worst_E, worst_L);
  EXPECT_LT(worst_E, 1e-6);
  EXPECT_LT(worst_L, 1e-6);
  EXPECT_LT(std::abs(norm(w.state().angmom[0]) / norm(L0) - 1), 1e-12);
}

TEST(Integrate, SpinNearIntermediateAxisFlipsWithEulerTopHalfPeriodWithin1Percent) {
  const double dt = 1e-9;
  World w(free_body_model(dt));
  const Vec3 I = w.model().types[0].inertia;
  const double w0 = 1e6;  // rad/s: 1e-3 rad per step
  const Vec3 wb{0, w0, 0.02 * w0};  // body frame = world frame at q = identity
  w.add_clump(0, {0, 0, 0}, {}, {}, wb);
  const double M2 = I.y * I.y * wb.y * wb.y + I.z * I.z * wb.z * wb.z;
  const double E2 = I.y * wb.y * wb.y + I.z * wb.z * wb.z;  // 2 E
  ASSERT_GT(M2, E2 * I.y);
  const double nu = std::sqrt((I.z - I.y) * (M2 - E2 * I.x) / (I.x * I.y * I.z));
  const double k2 = (I.y - I.x) * (E2 * I.z - M2) / ((I.z - I.y) * (M2 - E2 * I.x));
  const double half = 2 * std::comp_ellint_1(std::sqrt(k2)) / nu;

  std::vector<double> flips;
  double prev = rotate_inv(w.state().quat[0], w.state().angmom[0]).y, t_prev = 0;
  const double E0 = kinetic(w);
  double worst_E = 0;
  for (int k = 0; k < 100000; ++k) {
    w.step();
    const double ly = rotate_inv(w.state().quat[0], w.state().angmom[0]).y;
    const double t = w.state().time;
    if ((ly < 0) != (prev < 0)) flips.push_back(t_prev + (t - t_prev) * prev / (prev - ly));
    prev = ly;
    t_prev = t;
    worst_E = std::max(worst_E, std::abs(kinetic(w) / E0 - 1));
  }
  ASSERT_GE(flips.size(), 4u) << "no Dzhanibekov flips";
  // sn starts at tau = K (the spin starts on the intermediate axis): first flip at K/nu
  const double mean = (flips.back() - flips.front()) / static_cast<double>(flips.size() - 1);
  std::printf("Dzhanibekov: %zu flips, half-period %.5g s vs Euler top %.5g s (err %.3f %%), "
              "energy error %.2e\n",
              flips.size(), mean, half, 100 * (mean / half - 1), worst_E);
  EXPECT_LT(std::abs(mean / half - 1), 0.01);
  EXPECT_NEAR(flips.front() / (0.5 * half), 1.0, 0.01);
  EXPECT_LT(worst_E, 1e-6);
}

TEST(Integrate, VelocityVerletIsExactForConstantAcceleration) {
  Model m = free_body_model(1e-8);
  m.stepping.gravity = {0, 0, -9.81};
  World w(std::move(m));
  w.add_clump(0, {0, 0, 0}, {}, {0.1, 0, 0.2});
  const int n = 1000;
  w.run(n);
  const double t = n * 1e-8;
  EXPECT_NEAR(w.state().pos[0].x, 0.1 * t, 1e-15);
  EXPECT_NEAR(w.state().pos[0].z, 0.2 * t - 0.5 * 9.81 * t * t, 1e-15);
  EXPECT_NEAR(w.state().vel[0].z, 0.2 - 9.81 * t, 1e-12);
  EXPECT_NEAR(w.state().time, t, 1e-18);
}

}  // namespace

// The integrator's division-free helpers against their plain forms: rotation_by(w, dt) is the
// rotation by |w| dt about w (axis_angle with libm sin/cos) to 4e-16 in every component, on
// both sides of the series threshold and for w = 0; renormalized() is q/|q| to 4e-16 for a
// quaternion unit to rounding and falls back to the plain form when it is not.
TEST(Integrate, DivisionFreeRotationAndRenormalisationEqualThePlainForms) {
  std::mt19937_64 rng(9);
  auto uni = [&]() { return static_cast<double>(rng() >> 11) * 0x1.0p-53 - 0.5; };
  double worst_rot = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vec3 w{uni(), uni(), uni()};
    const double half = std::pow(10.0, -8 + 7.5 * (uni() + 0.5));  // x from 1e-8 to ~0.3
    const double dt = 2 * half / norm(w);
    const Quat a = rotation_by(w, dt);
    const double wn = norm(w), x = 0.5 * wn * dt;
    const Vec3 u = (1.0 / wn) * w;
    const Quat b{std::cos(x), u.x * std::sin(x), u.y * std::sin(x), u.z * std::sin(x)};
    for (double d : {a.w - b.w, a.x - b.x, a.y - b.y, a.z - b.z}) worst_rot = std::max(worst_rot, std::abs(d));
  }
  EXPECT_LT(worst_rot, 4e-16);
  const Quat id = rotation_by(Vec3{0, 0, 0}, 1e-8);
  EXPECT_EQ(id.w, 1.0);
  EXPECT_EQ(id.x, 0.0);
  double worst_norm = 0;
  for (int k = 0; k < 2000; ++k) {
    Quat q = normalized(Quat{uni(), uni(), uni(), uni()});
    const double e = (k % 2 ? 1e-9 : 1e-3) * uni();  // unit to rounding-ish, then far from it
    q = {q.w * (1 + e), q.x * (1 + e), q.y * (1 + e), q.z * (1 + e)};
    const Quat a = renormalized(q), b = normalized(q);
    for (double d : {a.w - b.w, a.x - b.x, a.y - b.y, a.z - b.z}) worst_norm = std::max(worst_norm, std::abs(d));
  }
  EXPECT_LT(worst_norm, 4e-16);
}

// first_half_clump_pair and second_half_clump_pair (two general rotations in the lanes of a
// vector register) give the bits of first/second_half_clump one clump at a time, and
// spheres_clump's offsets (two spheres in the lanes) those of rotate(), and spheres_clumps' (four
// clumps' spheres in AVX2 lanes) those of spheres_clump: an asymmetric clump, a dimer, a lone sphere and
// an isotropic clump in every pairing, spun from slowly to beyond the sine series' range
// (|w| dt / 4 > 2e-2: the pair then goes one at a time), under gravity and a torque, 200
// steps. Fails if an operation of the lane form differs from the scalar one in order or kind.
TEST(Integrate, TwoClumpsInVectorLanesGetTheBitsOfOneAtATime) {
  Model m = free_body_model(2e-8);
  m.stepping.gravity = {0, 0, -9.81};
  ClumpType dimer, ball, iso;
  dimer.shape = make_clump_template({{{-5e-6, 0, 0}, 8e-6}, {{5e-6, 0, 0}, 8e-6}}, "dimer");
  ball.shape = make_clump_template({{{0, 0, 0}, 9e-6}}, "ball");
  iso.shape = make_clump_template({{{0, 0, 0}, 9e-6}}, "iso");
  iso.shape.centres[0].x = -0.0;  // the same sphere, through the general (not lone) path
  m.types.push_back(dimer);
  m.types.push_back(ball);
  m.types.push_back(iso);
  World w(m);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const int types[] = {0, 0, 1, 0, 0, 0, 2, 1, 1, 3, 0, 0, 0};  // pairs: 3 general, 3 not
  for (size_t k = 0; k < std::size(types); ++k) {
    const Quat q = normalized(Quat{u(rng), u(rng), u(rng), u(rng)});
    const Vec3 v{u(rng), u(rng), u(rng)}, spin{4e4 * u(rng), 4e4 * u(rng), 4e4 * u(rng)};
    // clump 5 (paired with the general clump 4): |w| dt / 4 ~ 0.07, libm's sine
    w.add_clump(types[k], {100e-6 * static_cast<double>(k), 0, 50e-6}, q, v, k == 5 ? Vec3{2e7, -1e7, 1e7} : spin);
  }
  w.prepare();
  State one = w.state(), two = w.state();
  const Model& md = w.model();
  int lanes = 0, alone = 0;
  auto same = [](const auto& a, const auto& b) { return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof a[0]) == 0; };
  for (int step = 0; step < 200; ++step) {
    for (size_t c = 0; c < one.n_clumps(); ++c) first_half_clump(md, one, c);
    for (size_t c = 0; c + 1 < two.n_clumps(); c += 2) (first_half_clump_pair(md, two, c) ? lanes : alone)++;
    first_half_clump(md, two, two.n_clumps() - 1);  // an odd count: the last alone
    ASSERT_TRUE(same(one.quat, two.quat)) << "step " << step;
    ASSERT_TRUE(same(one.omega, two.omega)) << "step " << step;
    ASSERT_TRUE(same(one.pos, two.pos) && same(one.vel, two.vel) && same(one.angmom, two.angmom)) << "step " << step;
    // the second half-kick with a load per clump (a torque, so that the momentum changes)
    auto load = [&](size_t c) {
      const double k = static_cast<double>(c + 1);
      return ClumpLoad{Vec3{1e-12 * k, -2e-12, 3e-13}, Vec3{1e-20 * k, -2e-20, 3e-20 / k}};
    };
    for (size_t c = 0; c < one.n_clumps(); ++c) second_half_clump(md, one, c, load(c));
    for (size_t c = 0; c + 1 < two.n_clumps(); c += 2) second_half_clump_pair(md, two, c, load(c), load(c + 1));
    second_half_clump(md, two, two.n_clumps() - 1, load(two.n_clumps() - 1));
    ASSERT_TRUE(same(one.omega, two.omega) && same(one.vel, two.vel) && same(one.angmom, two.angmom)) << "step " << step;
    // the sphere offsets, two spheres at a time in the lanes: rotate()'s bits
    for (size_t c = 0; c < two.n_clumps(); ++c) {
      spheres_clump(md, two, c);
      const ClumpTemplate& t = md.types[static_cast<size_t>(two.clump_type[c])].shape;
      for (size_t k = 0; k < t.centres.size(); ++k) {
        const Vec3 off = rotate(two.quat[c], t.centres[k]), got = two.sphere_offset[two.clump_first_sphere[c] + k];
        ASSERT_EQ(std::memcmp(&off, &got, sizeof off), 0) << "clump " << c << " sphere " << k;
      }
    }
  }
  std::printf("pairs: %d in lanes, %d one at a time\n", lanes, alone);
  // four at a time (AVX2 lanes where the CPU has them, else two pairs): quads (0-3) general and
  // in range, (4-7) with clump 5 out of range and a sphere, (8-11) with an isotropic clump
  State four = w.state();
  one = w.state();
  int quads = 0;
  for (int step = 0; step < 200; ++step) {
    for (size_t c = 0; c < one.n_clumps(); ++c) first_half_clump(md, one, c);
    for (size_t c = 0; c + 3 < four.n_clumps(); c += 4) quads += first_half_clump_quad(md, four, c);
    first_half_clump(md, four, four.n_clumps() - 1);
    ASSERT_TRUE(same(one.quat, four.quat) && same(one.omega, four.omega)) << "step " << step;
    ASSERT_TRUE(same(one.pos, four.pos) && same(one.vel, four.vel) && same(one.angmom, four.angmom)) << "step " << step;
    // the sphere offsets of four clumps at a time (their spheres in the lanes; the quads hold
    // 1, 2 or 5 spheres per clump, a lone sphere and the -0 sphere): spheres_clump's bits
    for (size_t c = 0; c < one.n_clumps(); ++c) spheres_clump(md, one, c);
    for (size_t c = 0; c + 3 < four.n_clumps(); c += 4) spheres_clumps(md, four, c, c + 4);
    spheres_clumps(md, four, four.n_clumps() - 1, four.n_clumps());
    ASSERT_TRUE(same(one.sphere_offset, four.sphere_offset) && same(one.sphere_pos, four.sphere_pos)) << "step " << step;
  }
  std::printf("quads: %d in lanes (AVX2 %s)\n", quads, cpu_has_avx2() ? "yes" : "no: as pairs");
  EXPECT_EQ(quads, 200);
  EXPECT_EQ(lanes, 3 * 200);  // (0,1), (2,3), (10,11): general pairs in range
  EXPECT_EQ(alone, 3 * 200);  // (4,5): clump 5 out of range; (6,7), (8,9): a sphere, an isotropic clump
}

// Eight general clumps at a time in AVX-512 lanes (first_half_clump_oct and spheres_clumps of
// eight as two quads, World::step's pairs of quads): the bits of one at a time, 200 steps; octs (0-7) dimers
// and tetramers in range and (8-15) with clump 12 spinning out of the series' range (all eight
// then one at a time); (16-23) holds a sphere, so the oct declines and changes nothing.
TEST(Integrate, EightClumpsInAvx512LanesGetTheBitsOfOneAtATime) {
  if (!cpu_has_avx512()) GTEST_SKIP() << "no AVX-512 on this CPU: no eight lanes";
  Model m = free_body_model(2e-8);
  m.stepping.gravity = {0, 0, -9.81};
  ClumpType dimer, tetra, ball;
  dimer.shape = make_clump_template({{{-5e-6, 0, 0}, 8e-6}, {{5e-6, 0, 0}, 8e-6}}, "dimer");
  tetra.shape = make_clump_template(
      {{{-5e-6, 0, 0}, 6e-6}, {{5e-6, 0, 0}, 7e-6}, {{0, 6e-6, 0}, 6e-6}, {{0, 2e-6, 5e-6}, 5e-6}}, "tetra");
  ball.shape = make_clump_template({{{0, 0, 0}, 9e-6}}, "ball");
  m.types = {dimer, tetra, ball};
  World w(m);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (size_t k = 0; k < 24; ++k) {
    const Quat q = normalized(Quat{u(rng), u(rng), u(rng), u(rng)});
    const Vec3 v{u(rng), u(rng), u(rng)}, spin{4e4 * u(rng), 4e4 * u(rng), 4e4 * u(rng)};
    const int type = k == 19 ? 2 : static_cast<int>(k % 2);
    w.add_clump(type, {100e-6 * static_cast<double>(k), 0, 50e-6}, q, v, k == 12 ? Vec3{2e7, -1e7, 1e7} : spin);
  }
  w.prepare();
  const Model& md = w.model();
  State one = w.state(), eight = w.state();
  auto same = [](const auto& a, const auto& b) { return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof a[0]) == 0; };
  int octs = 0;
  for (int step = 0; step < 200; ++step) {
    for (size_t c = 0; c < one.n_clumps(); ++c) first_half_clump(md, one, c);
    octs += first_half_clump_oct(md, eight, 0);
    octs += first_half_clump_oct(md, eight, 8);
    const State before = eight;
    ASSERT_FALSE(first_half_clump_oct(md, eight, 16));  // a sphere among them: nothing done
    ASSERT_TRUE(same(before.quat, eight.quat) && same(before.vel, eight.vel) && same(before.pos, eight.pos));
    first_half_clump_quad(md, eight, 16);
    first_half_clump_quad(md, eight, 20);
    ASSERT_TRUE(same(one.quat, eight.quat) && same(one.omega, eight.omega)) << "step " << step;
    ASSERT_TRUE(same(one.pos, eight.pos) && same(one.vel, eight.vel) && same(one.angmom, eight.angmom)) << "step " << step;
    // the sphere offsets of eight clumps (two quads; 2 or 4 spheres per clump, a sphere in 16-23)
    for (size_t c = 0; c < one.n_clumps(); ++c) spheres_clump(md, one, c);
    for (size_t c = 0; c < eight.n_clumps(); c += 8) spheres_clumps(md, eight, c, c + 8);
    ASSERT_TRUE(same(one.sphere_offset, eight.sphere_offset) && same(one.sphere_pos, eight.sphere_pos)) << "step " << step;
  }
  EXPECT_EQ(octs, 2 * 200);
}

// The general clumps gathered into octs wherever they sit among spheres and isotropic clumps
// (first_half_clumps_gathered, World::step's path for beds of mixed types): the bits of one at
// a time, 200 steps, over a chunk of 64 clumps (its general ones in five octs, one with clump
// 13 spinning out of the series' range, so all eight one at a time, then a quad) and a chunk of
// the last 7 (a quad and one alone). A chunk longer than kFirstHalfGathered is declined unchanged.
TEST(Integrate, GeneralClumpsGatheredIntoOctsGetTheBitsOfOneAtATime) {
  if (!cpu_has_avx512()) GTEST_SKIP() << "no AVX-512 on this CPU: no eight lanes";
  Model m = free_body_model(2e-8);
  m.stepping.gravity = {0, 0, -9.81};
  ClumpType dimer, tetra, ball, iso;
  dimer.shape = make_clump_template({{{-5e-6, 0, 0}, 8e-6}, {{5e-6, 0, 0}, 8e-6}}, "dimer");
  tetra.shape = make_clump_template(
      {{{-5e-6, 0, 0}, 6e-6}, {{5e-6, 0, 0}, 7e-6}, {{0, 6e-6, 0}, 6e-6}, {{0, 2e-6, 5e-6}, 5e-6}}, "tetra");
  ball.shape = make_clump_template({{{0, 0, 0}, 9e-6}}, "ball");
  iso.shape = make_clump_template({{{0, 0, 0}, 9e-6}}, "iso");
  iso.shape.centres[0].x = -0.0;  // isotropic, through the general (not lone) path
  m.types = {dimer, tetra, ball, iso};
  World w(m);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  const size_t n = 71;
  int general = 0;
  for (size_t k = 0; k < n; ++k) {
    const Quat q = normalized(Quat{u(rng), u(rng), u(rng), u(rng)});
    const Vec3 v{u(rng), u(rng), u(rng)}, spin{4e4 * u(rng), 4e4 * u(rng), 4e4 * u(rng)};
    const int type = k % 5 == 2 ? 2 : k % 7 == 3 ? 3 : static_cast<int>(k % 2);
    general += (type < 2 && k < 64);
    w.add_clump(type, {100e-6 * static_cast<double>(k), 0, 50e-6}, q, v, k == 13 ? Vec3{2e7, -1e7, 1e7} : spin);
  }
  ASSERT_EQ(general, 44);  // five octs and a quad in the first chunk
  w.prepare();
  const Model& md = w.model();
  State one = w.state(), gathered = w.state();
  auto same = [](const auto& a, const auto& b) { return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof a[0]) == 0; };
  for (int step = 0; step < 200; ++step) {
    for (size_t c = 0; c < n; ++c) first_half_clump(md, one, c);
    const State before = gathered;
    ASSERT_FALSE(first_half_clumps_gathered(md, gathered, 0, kFirstHalfGathered + 1));
    ASSERT_TRUE(same(before.quat, gathered.quat) && same(before.vel, gathered.vel) && same(before.pos, gathered.pos));
    ASSERT_TRUE(first_half_clumps_gathered(md, gathered, 0, 64));
    ASSERT_TRUE(first_half_clumps_gathered(md, gathered, 64, n));
    ASSERT_TRUE(same(one.quat, gathered.quat) && same(one.omega, gathered.omega)) << "step " << step;
    ASSERT_TRUE(same(one.pos, gathered.pos) && same(one.vel, gathered.vel) && same(one.angmom, gathered.angmom))
        << "step " << step;
  }
}

// first_half_plain_spheres / second_half_plain_spheres (World::step's path for blocks of plain
// spheres) give the bits of the general stages (first_half_clumps + spheres_clump;
// reduce_clump + second_half_clump): spheres of two sizes with contact forces and torques of
// both signs (and -0), velocities and spins as small as a step's kicks (so that a rounding of
// the kick shows), periodic in y so that the wrap is taken, 300 steps. They decline
// (returning false, changing nothing) for a block with a dimer, with a sphere whose centre is
// -0 (the general path), or under a body force. Both with multi-sphere types in the model (the
// loads kept between the half-kicks) and without (re-summed).
namespace {
// compound: the model also has a dimer and a -0-centred sphere (clumps 10, 11), so that the loads
// are kept between the half-kicks (stores_clump_load); else only plain spheres (re-summed)
void plain_spheres_case(bool compound) {
  Model m = free_body_model(2e-8);
  m.stepping.gravity = {0, 0, -9.81};
  m.domain.periodic_y = true;
  m.domain.width = 60e-6;
  ClumpType ball, big, dimer, iso;
  ball.shape = make_clump_template({{{0, 0, 0}, 9e-6}}, "ball");
  big.shape = make_clump_template({{{0, 0, 0}, 14e-6}}, "big");
  dimer.shape = make_clump_template({{{-5e-6, 0, 0}, 8e-6}, {{5e-6, 0, 0}, 8e-6}}, "dimer");
  iso.shape = make_clump_template({{{0, 0, 0}, 9e-6}}, "iso");
  iso.shape.centres[0].x = -0.0;
  m.types = {ball, big, dimer, iso};
  if (!compound) m.types = {ball, big};
  World w(m);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 10; ++k)  // clumps 0-7 plain spheres (two blocks of four), 8-9 too
    w.add_clump(k % 3 == 0 ? 1 : 0, {40e-6 * k, 59e-6 * (0.5 + 0.5 * u(rng)), 50e-6}, Quat{},
                {1e-6 * u(rng), 2e-6 * u(rng), 1e-6 * u(rng)}, {1e-4 * u(rng), 1e-4 * u(rng), 1e-4 * u(rng)});
  w.state().pos[0].y = 59.999e-6;  // crosses y = W in its first steps
  w.state().vel[0].y = 1.0;
  w.add_clump(compound ? 2 : 0, {500e-6, 0, 50e-6}, Quat{}, {}, {});  // 10: a dimer
  w.add_clump(compound ? 3 : 0, {540e-6, 0, 50e-6}, Quat{}, {}, {});  // 11: the -0 centre
  w.add_clump(0, {580e-6, 0, 50e-6}, Quat{}, {}, {});   // 12, 13: spheres with them
  w.add_clump(0, {620e-6, 0, 50e-6}, Quat{}, {}, {});
  w.prepare();
  const Model& md = w.model();
  ASSERT_EQ(stores_clump_load(md), compound);
  State gen = w.state(), lean = w.state();
  auto same = [](const auto& a, const auto& b) { return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof a[0]) == 0; };
  auto contact_forces = [&](State& s, int step) {
    for (size_t i = 0; i < s.n_spheres(); ++i) {
      const double k = static_cast<double>(i + 1) * (1 + step % 7);
      s.sphere_force[i] = {1e-9 * k * u(rng), -2e-9 * u(rng), i == 3 ? -0.0 : 3e-10 * u(rng)};
      s.sphere_torque[i] = {1e-17 * k * u(rng), i == 5 ? -0.0 : -2e-17 * u(rng), 3e-17 * u(rng)};
    }
  };
  int wraps = 0;
  for (int step = 0; step < 300; ++step) {
    const double y0 = gen.pos[0].y;
    first_half_clumps(md, gen, 0, 4);
    first_half_clumps(md, gen, 4, 8);
    first_half_clumps(md, gen, 8, 10);
    for (size_t c = 0; c < 10; ++c) spheres_clump(md, gen, c);
    ASSERT_TRUE(first_half_plain_spheres(md, lean, 0, 4) && first_half_plain_spheres(md, lean, 4, 8) &&
                first_half_plain_spheres(md, lean, 8, 10));
    wraps += std::abs(gen.pos[0].y - y0) > 30e-6;
    ASSERT_TRUE(same(gen.pos, lean.pos) && same(gen.vel, lean.vel) && same(gen.angmom, lean.angmom)) << "first half, step " << step;
    ASSERT_TRUE(same(gen.omega, lean.omega) && same(gen.sphere_pos, lean.sphere_pos) &&
                same(gen.sphere_offset, lean.sphere_offset)) << "first half, step " << step;
    // the contact stage's forces, the same in both (as a step computes them between its halves,
    // so that a load kept from the sums, kick_load's, is that of the spheres' forces)
    const std::mt19937_64 keep = rng;
    contact_forces(gen, step);
    rng = keep;
    contact_forces(lean, step);
    for (size_t c = 0; c < 10; ++c) second_half_clump(md, gen, c, reduce_clump(md, gen, c));
    ASSERT_TRUE(second_half_plain_spheres(md, lean, 0, 4) && second_half_plain_spheres(md, lean, 4, 8) &&
                second_half_plain_spheres(md, lean, 8, 10));
    ASSERT_TRUE(same(gen.vel, lean.vel) && same(gen.angmom, lean.angmom) && same(gen.omega, lean.omega)) << "second half, step " << step;
  }
  EXPECT_GT(wraps, 0);  // the periodic wrap was exercised
  if (!compound) return;
  // the blocks it must decline, leaving the state as it was
  const State before = lean;
  EXPECT_FALSE(first_half_plain_spheres(md, lean, 10, 14));  // a dimer
  EXPECT_FALSE(first_half_plain_spheres(md, lean, 11, 14));  // the -0 centre
  EXPECT_FALSE(second_half_plain_spheres(md, lean, 10, 14));
  EXPECT_FALSE(second_half_plain_spheres(md, lean, 11, 13));
  EXPECT_TRUE(same(before.vel, lean.vel) && same(before.pos, lean.pos) && same(before.sphere_pos, lean.sphere_pos));
  Model mb = md;
  mb.body_forces.push_back(body::make_body_force(body::body_force_names().front()));
  EXPECT_FALSE(first_half_plain_spheres(mb, lean, 12, 14));
  EXPECT_FALSE(second_half_plain_spheres(mb, lean, 12, 14));
  EXPECT_TRUE(first_half_plain_spheres(md, lean, 12, 14));
}
}  // namespace

TEST(Integrate, PlainSpheresGetTheBitsOfTheGeneralStages) {
  plain_spheres_case(true);
  plain_spheres_case(false);
}
