// Model::finalize (engine/core/model.cpp): the Rayleigh time of physics.md section 7 and the
// time-step check (a dt above it is an InputError), pair parameters from the materials.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/contact/registry.h"
#include "engine/core/world.h"
#include "engine/util/errors.h"

using namespace spreadlab;

namespace {

Model one_sphere_model(double r, double dt) {
  Model m;
  m.materials.push_back(Material{});
  m.law = contact::make_law({});
  ClumpType t;
  t.shape = make_clump_template({{{0, 0, 0}, r}});
  m.types.push_back(t);
  ClumpType big;
  big.shape = make_clump_template({{{0, 0, 0}, 3 * r}, {{2 * r, 0, 0}, 2 * r}});
  m.types.push_back(big);
  m.stepping.dt = dt;
  return m;
}

TEST(Model, RayleighTimeMatchesFormulaForSmallestSphere) {
  const Material mat;
  const double r = 7e-6;
  const double G = mat.E / (2 * (1 + mat.nu));
  const double tr = std::numbers::pi * r * std::sqrt(mat.rho / G) / (0.1631 * mat.nu + 0.8766);
  EXPECT_NEAR(rayleigh_time(r, mat) / tr, 1.0, 1e-12);
  // the model's Rayleigh time is that of its smallest sphere (paper: ~1e-8 s steps at 2.1 GPa)
  Model m = one_sphere_model(r, 1e-9);
  m.finalize();
  EXPECT_NEAR(rayleigh_time(m) / tr, 1.0, 1e-12);
  EXPECT_GT(tr, 1e-8);
  EXPECT_LT(tr, 1e-7);
}

TEST(Model, TimeStepAboveRayleighTimeIsRejectedWithInputError) {
  const double r = 7e-6;
  const double tr = rayleigh_time(r, Material{});
  EXPECT_THROW(World(one_sphere_model(r, 1.01 * tr)), InputError);
  EXPECT_THROW(World(one_sphere_model(r, 0)), InputError);
  EXPECT_THROW(World(one_sphere_model(r, -1e-9)), InputError);
  EXPECT_NO_THROW(World(one_sphere_model(r, 0.99 * tr)));
  try {
    World w(one_sphere_model(r, 2 * tr));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("Rayleigh"), std::string::npos) << e.what();
  }
}

TEST(Model, PairParametersFollowPhysicsSection3) {
  Material a, b;
  b.E = 5e9;
  b.nu = 0.25;
  a.restitution = 0.64;
  const contact::PairParams p = make_pair_params(a, b);
  EXPECT_NEAR(p.Estar, 1 / ((1 - 0.09) / 2.1e9 + (1 - 0.0625) / 5e9), 1e-6 * p.Estar);
  EXPECT_NEAR(p.Gstar, 1 / (2 * 1.7 * 1.3 / 2.1e9 + 2 * 1.75 * 1.25 / 5e9), 1e-6 * p.Gstar);
  const double le = std::log(0.64);
  EXPECT_NEAR(p.beta, le / std::sqrt(le * le + std::numbers::pi * std::numbers::pi), 1e-12);
  Material e1;
  e1.restitution = 1.0;
  EXPECT_EQ(make_pair_params(e1, e1).beta, 0.0);
}

TEST(Model, BadMaterialIsRejected) {
  Model m = one_sphere_model(7e-6, 1e-9);
  m.materials[0].nu = 0.5;
  EXPECT_THROW(m.finalize(), InputError);
}

}  // namespace
