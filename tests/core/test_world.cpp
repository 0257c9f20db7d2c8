// World (engine/core/world.cpp): check_state stops a blown-up run with a BlowUpError naming the
// step, the clump and a dt hint; blade commands are applied between steps; the neighbour list
// is rebuilt before an unlisted pair can touch.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "engine/contact/registry.h"
#include "engine/core/hash.h"
#include "engine/core/neighbours.h"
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
  const std::string msg = blow_up_message(w, 2 * kOverSpeedSteps);
  ASSERT_FALSE(msg.empty()) << "no BlowUpError";
  // shot out over the limit at the first step, and on at that speed (free flight)
  EXPECT_NE(msg.find("step " + std::to_string(kOverSpeedSteps) + " "), std::string::npos) << msg;
  EXPECT_NE(msg.find("clump 1 "), std::string::npos) << msg;
  EXPECT_NE(msg.find("dt"), std::string::npos) << msg;
  EXPECT_EQ(w.state().step, kOverSpeedSteps);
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
  EXPECT_NE(msg.find("not finite"), std::string::npos) << msg;
}

// A clump over the limit is a blow-up once some clump has been over it for kOverSpeedSteps
// steps in a row (a brief excursion, as a clump squeezed out from under the blade, is not).
TEST(World, ASpeedAboveTheLimitForKOverSpeedStepsIsABlowUp) {
  Model m = model();
  m.stepping.max_speed = 1.0;
  World w(std::move(m));
  w.add_clump(0, {0, 0, 1e-3}, {}, {0, 0, 0.9});
  EXPECT_NO_THROW(w.run(10));
  w.state().vel[0].x = 0.5;  // |v| = 1.03 > 1 from the next step on (it falls faster)
  EXPECT_NO_THROW(w.run(kOverSpeedSteps - 1));
  const std::string msg = blow_up_message(w, 1);
  ASSERT_FALSE(msg.empty()) << "no BlowUpError after " << kOverSpeedSteps << " steps over the limit";
  EXPECT_NE(msg.find("step " + std::to_string(10 + kOverSpeedSteps) + " "), std::string::npos) << msg;
  EXPECT_NE(msg.find("clump 0 "), std::string::npos) << msg;
  EXPECT_NE(msg.find("for 1000 steps in a row"), std::string::npos) << msg;
}

// model() without gravity (speeds stay as set) and a speed limit of 1 m/s
Model weightless_limited() {
  Model m = model();
  m.stepping.max_speed = 1.0;
  m.stepping.gravity = {0, 0, 0};
  return m;
}

TEST(World, AnExcursionOverTheLimitThatEndsIsNotABlowUp) {
  World w(weightless_limited());
  w.add_clump(0, {0, 0, 1e-3});
  w.add_clump(0, {200e-6, 0, 1e-3});
  w.state().vel[0] = {1.1, 0, 0};
  EXPECT_NO_THROW(w.run(kOverSpeedSteps - 1));  // over for one step less than it takes
  w.state().vel[0] = {0.9, 0, 0};               // back under: the count starts again
  EXPECT_NO_THROW(w.run(1));
  w.state().vel[1] = {0, 1.1, 0};               // another clump over, as long again
  EXPECT_NO_THROW(w.run(kOverSpeedSteps - 1));
  EXPECT_THROW(w.run(1), BlowUpError);
}

TEST(World, TenTimesTheLimitIsABlowUpAtOnce) {
  World w(weightless_limited());
  w.add_clump(0, {0, 0, 1e-3});
  EXPECT_NO_THROW(w.run(10));
  w.state().vel[0] = {0.99 * kHardSpeedFactor, 0, 0};
  EXPECT_NO_THROW(w.run(1));
  w.state().vel[0] = {1.01 * kHardSpeedFactor, 0, 0};
  const std::string msg = blow_up_message(w, 1);
  ASSERT_FALSE(msg.empty()) << "no BlowUpError at " << kHardSpeedFactor << " times the limit";
  EXPECT_NE(msg.find("step 12 "), std::string::npos) << msg;
  EXPECT_NE(msg.find("times the limit"), std::string::npos) << msg;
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

// The neighbour list is rebuilt once the two largest moves since the last build sum to the skin
// (neighbours.h list_may_miss_pairs), not when any one move reaches half of it: two spheres flying at
// each other (the case the rule is tight for) touch on the same step, with the same bits, as
// with a rebuild before every step; one sphere flying past still ones rebuilds once per skin of
// travel, half as often as the half-skin rule. Fails if the rule let a pair come into contact
// unlisted (the first case's hash and first contact step) or were the old one (the count).
namespace {

struct Flight {
  uint64_t hash;
  long first_contact;  // step of the first touching entry (-1: none)
  int64_t builds;
};

Flight fly(double v_left, double v_right, bool rebuild_every_step) {
  Model m = model();
  m.planes.clear();
  m.stepping.gravity = {0, 0, 0};
  m.stepping.skin = 2e-6;
  World w(m);
  const double r = 10e-6;
  w.add_clump(0, {0, 0, 0}, {}, {v_left, 0, 0});
  w.add_clump(0, {2 * r + 3 * m.stepping.skin, 0, 0}, {}, {v_right, 0, 0});
  w.add_clump(0, {0, 60e-6, 0});  // a still sphere beside them
  Flight f{0, -1, 0};
  for (long k = 0; k < 400; ++k) {
    if (rebuild_every_step && w.ready()) update_neighbours(w.model(), w.state(), true);
    w.step();
    bool touching = false;
    for (uint8_t t : w.state().nb.touching) touching = touching || t;
    if (touching && f.first_contact < 0) f.first_contact = k;
  }
  f.hash = state_hash(w.state());
  f.builds = w.state().nb.builds;
  return f;
}

}  // namespace

TEST(World, TheListIsRebuiltWhenTheTwoLargestMovesSumToTheSkin) {
  // head on at 1 m/s each: 4e-8 m closer per step, the 6 um gap closed at step ~150
  const Flight rule = fly(1.0, -1.0, false), every = fly(1.0, -1.0, true);
  EXPECT_GT(rule.first_contact, 100);
  EXPECT_EQ(rule.first_contact, every.first_contact);
  EXPECT_EQ(rule.hash, every.hash);
  EXPECT_LT(rule.builds, every.builds / 10);
  // one sphere at 1 m/s among still ones: 400 x 2e-8 m = 8 um = 4 skins of travel, so about 4
  // rebuilds after the first (the half-skin rule: 8)
  const Flight lone = fly(1.0, 0.0, false);
  EXPECT_GE(lone.builds, 1 + 3);
  EXPECT_LE(lone.builds, 1 + 5);
}
