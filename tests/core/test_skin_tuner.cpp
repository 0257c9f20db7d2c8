// The skin's tuner (engine/core/skin_tuner.h): on a synthetic cost with a known best skin it
// climbs there and stays within a factor step of it, turns round at its bounds, and in a World
// it changes which pairs the list holds and when it is rebuilt but no bit of the trajectory.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/core/hash.h"
#include "engine/core/skin_tuner.h"
#include "small_packing.h"

namespace spreadlab {
namespace {

// A run whose spheres move `v` per step: a list of skin s lasts s / v steps, its build costs
// `rebuild` seconds, and each step b * s beyond a base (the longer list's tests). The cost per
// step, rebuild / (s / v) + b s, is least at s* = sqrt(rebuild v / b).
struct SyntheticRun {
  double v = 1e-9, rebuild = 2e-3, b = 1.0;  // m per step, s, s per m per step
  double best() const { return std::sqrt(rebuild * v / b); }
  // lives of the tuner's skins for `steps` steps; returns the skins of the last `tail` lives
  std::vector<double> run(SkinTuner& t, int64_t steps, size_t tail) const {
    std::vector<double> skins;
    int64_t done = 0;
    while (done < steps) {
      const double s = t.at_build();
      skins.push_back(s);
      const int64_t life = std::max<int64_t>(1, static_cast<int64_t>(s / v));
      for (int64_t k = 0; k < life; ++k) t.add_step((k == 0 ? rebuild : 0) + 1e-4 + b * s);
      done += life;
    }
    return {skins.end() - static_cast<std::ptrdiff_t>(std::min(tail, skins.size())), skins.end()};
  }
};

TEST(SkinTuner, ClimbsToTheCheapestSkinAndStaysWithinAStepOfIt) {
  const SyntheticRun r;
  const double best = r.best();  // ~4.5e-8 m
  for (const double start : {best * 6, best / 6}) {
    SkinTuner t;
    t.start(start, best / 20, best * 20, 500);
    EXPECT_DOUBLE_EQ(t.skin(), start);
    const std::vector<double> last = r.run(t, 400000, 60);
    EXPECT_GT(t.trials(), 20);
    for (double s : last) {
      EXPECT_LE(s, best * kSkinFactor * kSkinFactor * 1.0001) << "from " << start;
      EXPECT_GE(s, best / (kSkinFactor * kSkinFactor) / 1.0001) << "from " << start;
    }
  }
}

TEST(SkinTuner, TurnsRoundAtItsBoundsAndNeverLeavesThem) {
  const SyntheticRun r;
  const double best = r.best();
  SkinTuner t;
  const double lo = best * 3, hi = best * 12;  // the best skin below the range
  t.start(best * 6, lo, hi, 500);
  const std::vector<double> all = r.run(t, 400000, 100000);
  for (double s : all) {
    EXPECT_GE(s, lo);
    EXPECT_LE(s, hi);
  }
  const std::vector<double> last = r.run(t, 100000, 30);
  for (double s : last) EXPECT_LE(s, lo * kSkinFactor * kSkinFactor * 1.0001);  // at the bound it can reach
}

TEST(SkinTuner, NothingMovesBeforeATrialIsComplete) {
  SkinTuner t;
  t.start(1e-6, 1e-7, 1e-5, 1000);
  t.add_step(1.0);  // before the first build: not counted
  EXPECT_EQ(t.at_build(), 1e-6);
  for (int k = 0; k < 999; ++k) t.add_step(1e-3);
  EXPECT_EQ(t.at_build(), 1e-6);  // 999 steps: not yet a trial
  t.add_step(1e-3);
  EXPECT_DOUBLE_EQ(t.at_build(), 1e-6 / kSkinFactor);  // the first move is down
  EXPECT_EQ(t.trials(), 1);
  // dearer there: back to 1e-6, held for kSkinHoldTrials trials, then the other side is tried
  for (int k = 0; k < 1000; ++k) t.add_step(2e-3);
  EXPECT_DOUBLE_EQ(t.at_build(), 1e-6);
  for (int trial = 1; trial < kSkinHoldTrials; ++trial) {
    for (int k = 0; k < 1000; ++k) t.add_step(1e-3);
    EXPECT_DOUBLE_EQ(t.at_build(), 1e-6) << "held, trial " << trial;
  }
  for (int k = 0; k < 1000; ++k) t.add_step(1e-3);
  EXPECT_DOUBLE_EQ(t.at_build(), 1e-6 * kSkinFactor);
  EXPECT_EQ(t.trials(), 2 + kSkinHoldTrials);
}

// In a World: a settling packing with the tuner on follows the trajectory of the fixed skin bit
// for bit (trials of kSkinTrialSteps steps: 20,000 steps hold several), its lists built with the
// tuner's skins.
TEST(SkinTuner, AWorldWithTheTunerOnKeepsEveryBitOfTheFixedSkin) {
  auto fixed = test::small_packing(test::threaded_spec(5));
  test::PackingSpec spec = test::threaded_spec(5);
  spec.skin_tune = true;
  auto tuned = test::small_packing(spec);
  const double skin = tuned->model().stepping.skin;
  int64_t builds_fixed = fixed->state().nb.builds, builds_tuned = tuned->state().nb.builds;
  bool other_skin = false;
  for (int k = 0; k < 20; ++k) {
    fixed->run(1000);
    tuned->run(1000);
    ASSERT_EQ(state_hash(fixed->state()), state_hash(tuned->state())) << "after " << (k + 1) * 1000 << " steps";
    const double s = tuned->state().nb.skin;
    EXPECT_GE(s, skin / 8 * 0.9999);
    EXPECT_LE(s, skin * 4 * 1.0001);
    other_skin = other_skin || std::abs(s - skin) > 1e-3 * skin;
    EXPECT_EQ(fixed->state().nb.skin, skin);
  }
  builds_fixed = fixed->state().nb.builds - builds_fixed;
  builds_tuned = tuned->state().nb.builds - builds_tuned;
  std::printf("skin tuner: %lld trials, skin %.3g -> %.3g m, %lld builds (fixed skin: %lld)\n",
              static_cast<long long>(tuned->skin_tuner().trials()), skin, tuned->state().nb.skin,
              static_cast<long long>(builds_tuned), static_cast<long long>(builds_fixed));
  EXPECT_GE(tuned->skin_tuner().trials(), 2);
  EXPECT_TRUE(other_skin);
}

}  // namespace
}  // namespace spreadlab
