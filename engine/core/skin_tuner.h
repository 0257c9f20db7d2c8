// The neighbour list's skin tuned as the run goes (Stepping::skin_tune), by the cost per step it
// measures, as HOOMD-blue tunes its neighbour list's buffer.
//
// Why: the skin trades the rows' distance tests (a longer list) against the rebuilds (a shorter
// life), and the best trade depends on the case and the machine: in the paper's full case (48k
// spheres whose data miss the L2 cache, a heap moving with the blade) 0.15 r_min was 3-5 %
// faster than the default 0.4, while the demo (4.6k spheres, in the cache) was 4 % slower at
// 0.2 and 17 % slower at 0.1 (docs/performance.md, session 28). The skin changes no bit of the
// results (tests/core/test_neighbours.cpp), so tuning it by wall time keeps every run's results
// the same; only the list's contents and rebuild steps depend on the timings.
//
// How: the skin is chosen at each list build. A trial holds one skin over whole list lives, at
// least kSkinTrialSteps steps and one life; its cost is its steps' wall time over their count
// (each life's rebuild included). After a trial the skin moves by kSkinFactor: on in the same
// direction if the cost fell; if not, back to the skin before, the better one, which it then
// holds for kSkinHoldTrials trials before it tries the next skin on the other side (so that near
// the best skin most of the run is spent at it, not on detours to its neighbours; a change of
// the run's phase is found at the next try). Within [lo, hi]; a bound reached turns it round.
// It is World's scratch, not in state files: a resumed run climbs again from the model's skin
// (the list read with the state keeps the skin it was built with, NeighbourList::skin).
#pragma once
#include <cstdint>

namespace spreadlab {

inline constexpr int64_t kSkinTrialSteps = 2000;
inline constexpr double kSkinFactor = 1.25;
inline constexpr int kSkinHoldTrials = 6;

class SkinTuner {
 public:
  // Starts at `skin` (m), within [lo, hi]; the first trial's move is down (a shorter list).
  void start(double skin, double lo, double hi, int64_t trial_steps = kSkinTrialSteps);
  bool started() const { return skin_ > 0; }
  // The skin for a list built now (m). Call at each build: it ends the life before it and, when
  // that completes a trial, moves the skin first.
  double at_build();
  // A step's wall time (s), counted to the life being measured (none before the first build).
  void add_step(double seconds);

  double skin() const { return skin_; }
  int64_t trials() const { return trials_; }  // trials completed (each moved the skin)

 private:
  double stepped() const;  // the skin one factor on in direction_
  double skin_ = 0, lo_ = 0, hi_ = 0;
  int64_t trial_steps_ = kSkinTrialSteps;
  int direction_ = -1;           // the next move: -1 down, +1 up
  double last_cost_ = -1;        // s per step of the last trial (< 0: none yet)
  double seconds_ = 0;           // of the trial's completed lives
  int64_t steps_ = 0;            // of the trial's completed lives
  double life_seconds_ = 0;      // of the life being measured
  int64_t life_steps_ = 0;
  bool in_life_ = false;         // a build has happened (a life is being measured)
  int64_t trials_ = 0;
  int hold_ = 0;                 // trials left to stay at the skin it went back to
};

}  // namespace spreadlab
