// World (engine/core/world.cpp): check_state stops a blown-up run with a BlowUpError naming the
// step, the clump and a dt hint; blade commands are applied between steps.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "engine/contact/registry.h"
#include "engine/core/world.h"
#include "engine/util/errors.h"

using namespace spreadlab;

namespace {

Model model() {
  Model m;
  m.materials.push_back(Material{});
  m.law = contact::make_law({});
  ClumpType t;
  t.shape = make_clump_template({{{0, 0, 0}, 10e-6}});
  m.types.push_back(t);
  m.planes.push_back({{0, 0, 0}, {0, 0, 1}, 0});
  m.stepping.dt = 2e-8;
  return m;
}

std::string blow_up_message(World& w, int max_steps) {
  try {
    w.run(max_steps);
  } catch (const BlowUpError& e) {
    return e.what();
  }
  return "";
}

TEST(World, DeepOverlapBlowsUpWithErrorNamingStepAndClump) {
  World w(model());
  w.add_clump(0, {0, 0, 1e-3});          // clump 0: falls freely, fine
  w.add_clump(0, {100e-6, 0, 5e-6});     // clump 1: half inside the floor
  const std::string msg = blow_up_message(w, 100);
  ASSERT_FALSE(msg.empty()) << "no BlowUpError";
  EXPECT_NE(msg.find("step 1 "), std::string::npos) << msg;
  EXPECT_NE(msg.find("clump 1 "), std::string::npos) << msg;
  EXPECT_NE(msg.find("dt"), std::string::npos) << msg;
  EXPECT_EQ(w.state().step, 1);
}

TEST(World, NaNVelocityBlowsUpAtTheNextStepNamingTheClump) {
  World w(model());
  w.add_clump(0, {0, 0, 1e-3});
  w.add_clump(0, {100e-6, 0, 1e-3});
  w.add_clump(0, {200e-6, 0, 1e-3});
  w.run(10);
  w.state().vel[1].x = std::numeric_limits<double>::quiet_NaN();
  const std::string msg = blow_up_message(w, 10);
  ASSERT_FALSE(msg.empty()) << "no BlowUpError";
  EXPECT_NE(msg.find("step 11 "), std::string::npos) << msg;
  EXPECT_NE(msg.find("clump 1 "), std::string::npos) << msg;
}

TEST(World, ASpeedAboveTheLimitIsABlowUp) {
  Model m = model();
  m.stepping.max_speed = 1.0;
  World w(std::move(m));
  w.add_clump(0, {0, 0, 1e-3}, {}, {0, 0, 0.9});
  EXPECT_NO_THROW(w.run(10));
  w.state().vel[0].x = 0.5;  // |v| = 1.03 > 1
  EXPECT_THROW(w.run(1), BlowUpError);
}

TEST(World, BladeSpeedCommandAppliesAtTheNextStep) {
  Model m = model();
  m.blade.enabled = true;
  World w(std::move(m));
  w.add_clump(0, {1e-3, 0, 1e-3});  // clear of the blade box x in [-0.9, 0] mm
  w.post_blade_speed(0.08);
  EXPECT_EQ(w.state().blade.speed, 0.0);
  w.step();
  EXPECT_EQ(w.state().blade.speed, 0.08);
  EXPECT_NEAR(w.state().blade.x_front, 0.08 * 2e-8, 1e-20);
}

}  // namespace
