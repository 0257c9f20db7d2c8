// The threads' shares of the step's loops (engine/core/loop_split.h): the cuts by measured time
// go where the predicted times are equal, move half way each time, and change no result bit,
// however far off they are.
#include "engine/core/loop_split.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <vector>

#include "engine/core/hash.h"
#include "engine/core/world.h"
#include "small_packing.h"

using namespace spreadlab;

TEST(LoopSplit, BalancedCutsEqualThePredictedTimes) {
  // thread 0: 50 items in 3 s, thread 1: 50 items in 1 s -> half of 4 s is reached at 2/3 of
  // thread 0's range
  EXPECT_EQ(LoopSplit::balanced_cuts({0, 50, 100}, {3, 1}), (std::vector<size_t>{0, 33, 100}));
  // the other way round: 1 s + 2/3 of thread 1's 3 s
  EXPECT_EQ(LoopSplit::balanced_cuts({0, 50, 100}, {1, 3}), (std::vector<size_t>{0, 67, 100}));
  // three threads, one of them with nothing to do: 6 s in all, cuts at 2 s (40 of thread 1's
  // 60 items in 3 s) and 4 s (all of them, then 10 of thread 2's 30 in 3 s)
  EXPECT_EQ(LoopSplit::balanced_cuts({0, 0, 60, 90}, {0, 3, 3}), (std::vector<size_t>{0, 40, 70, 90}));
  // no time recorded: the cuts stay
  EXPECT_EQ(LoopSplit::balanced_cuts({0, 10, 90}, {0, 0}), (std::vector<size_t>{0, 10, 90}));
}

TEST(LoopSplit, PrepareStartsEvenAndMovesHalfWayEveryInterval) {
  LoopSplit s;
  s.prepare(100, 2, true);
  EXPECT_EQ(s.cuts(), (std::vector<size_t>{0, 50, 100}));
  EXPECT_EQ(s.range(1, 2, 100), (std::pair<size_t, size_t>{50, 100}));
  // a team of another size, or another count, gets the even split
  EXPECT_EQ(s.range(1, 4, 100), (std::pair<size_t, size_t>{25, 50}));
  EXPECT_EQ(s.range(0, 2, 10), (std::pair<size_t, size_t>{0, 5}));
  for (int k = 1; k < LoopSplit::kInterval; ++k) {
    s.add_time(0, 3e-3);
    s.add_time(1, 1e-3);
    s.prepare(100, 2, true);
    ASSERT_EQ(s.cuts()[1], 50u) << "moved before the interval, at call " << k;
  }
  s.prepare(100, 2, true);  // the interval's call: target 33, half way from 50
  EXPECT_EQ(s.cuts()[1], 42u);
  // without balance the cuts stay, and a new count starts even again
  for (int k = 0; k < 2 * LoopSplit::kInterval; ++k) {
    s.add_time(0, 1);
    s.prepare(100, 2, false);
  }
  EXPECT_EQ(s.cuts()[1], 42u);
  s.prepare(80, 2, true);
  EXPECT_EQ(s.cuts(), (std::vector<size_t>{0, 40, 80}));
}

namespace {

// A small packing stepped on `threads` threads; skew >= 0 forces every loop's cut to that
// fraction of its items (balance off), skew < 0 leaves the cuts to `balance`.
uint64_t stepped_hash(int threads, double skew, bool balance) {
  omp_set_num_threads(threads);
  test::PackingSpec spec = test::threaded_spec(5);
  spec.balance_threads = balance && skew < 0;  // forced cuts stay where they are put
  const std::unique_ptr<World> packing = test::small_packing(spec);
  World& w = *packing;
  w.step();  // sizes the splits
  StepSplits& sp = w.splits();
  for (LoopSplit* l : {&sp.first_half, &sp.rows, &sp.gather_second_half}) {
    EXPECT_EQ(l->cuts().size(), static_cast<size_t>(threads) + 1);
    if (skew < 0 || threads != 2) continue;
    const size_t n = l->cuts().back();
    l->force_cuts({0, static_cast<size_t>(skew * static_cast<double>(n)), n});
  }
  w.run(700);
  if (skew >= 0 && threads == 2) {
    EXPECT_EQ(sp.rows.cuts()[1], static_cast<size_t>(skew * static_cast<double>(sp.rows.cuts()[2])));
  }
  omp_set_num_threads(1);
  return state_hash(w.state());
}

}  // namespace

TEST(LoopSplit, CutsFarOffOrBalancedGiveTheBitsOfOneThread) {
  const uint64_t one = stepped_hash(1, -1, true);
  EXPECT_EQ(stepped_hash(2, -1, true), one);     // balanced by the measured times
  EXPECT_EQ(stepped_hash(2, -1, false), one);    // even
  EXPECT_EQ(stepped_hash(2, 0.1, false), one);   // thread 1 takes 90 % of every loop
  EXPECT_EQ(stepped_hash(2, 0.93, false), one);  // thread 0 takes 93 %
  EXPECT_EQ(stepped_hash(2, 0.0, false), one);   // thread 0 takes nothing
}
