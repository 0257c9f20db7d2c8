// The threads' shares of one parallel loop of the step, cut so that their measured times even
// out (as LAMMPS' `balance ... weight time` or `fix balance`, within one process).
//
// Why: the step's loops were `schedule(static)`, an even count of items per thread. In the
// spreading case the items are not even: the spheres of the deposited layer touch the base and
// more neighbours than those of the heap's top, the blade's spheres have a wall each, and where
// the blade shears the heap new contacts (the law's scalar path) start. perf on demo.toml (2
// threads, session 21) had one thread waiting 11-23 % of the run at the barriers that end each
// loop. Each loop keeps contiguous ranges (a thread's positions, forces and slots stay in its
// core's cache, the reason for the static split: docs/performance.md, session 12), only the
// cuts move.
//
// The cuts never change a result bit: every item of these loops (a clump's kick, a block of
// pair rows, a sphere's gather) is computed alone, in its own fixed order, whichever thread
// takes it; the loops' reductions are maxima, and the slot hand-outs are sorted
// (tests/core/test_loop_split.cpp steps a packing with cuts forced far off and compares hashes).
#pragma once
#include <cstddef>
#include <utility>
#include <vector>

namespace spreadlab {

class LoopSplit {
 public:
  // Steps between two moves of the cuts: long enough that a thread's time is not one
  // scheduler tick's noise, short enough to follow the blade through the heap.
  static constexpr int kInterval = 64;

  // Called by one thread before the team's loop: fits the cuts to n items and `threads`
  // threads (an even split when either changed) and, every kInterval calls, moves them by the
  // times the threads recorded since the last move. balance = false keeps the even split.
  void prepare(size_t n, int threads, bool balance);
  // Thread t's items [first, second) of a team of `threads`; safe from every thread at once.
  // A team of another size than prepared (or an unprepared split) gets the even split.
  std::pair<size_t, size_t> range(int t, int threads, size_t n) const;
  // Adds thread t's seconds in this loop; each thread writes only its own (padded) counter.
  void add_time(int t, double seconds) {
    if (static_cast<size_t>(t) < busy_.size()) busy_[static_cast<size_t>(t)].s += seconds;
  }

  // For tests and the benchmark report: the cuts (threads + 1 of them, 0 .. n).
  const std::vector<size_t>& cuts() const { return cut_; }
  // For tests: sets the cuts (threads + 1 ascending values from 0 to n); prepare keeps them
  // until n or the thread count changes, and with balance = false it does not move them.
  void force_cuts(std::vector<size_t> cuts);

  // The even split of n items: thread t of `threads` starts at t * n / threads.
  static size_t even_cut(size_t n, int t, int threads) {
    return n * static_cast<size_t>(t) / static_cast<size_t>(threads);
  }
  // The cuts that give every thread the same predicted time, where thread t's recorded
  // busy[t] seconds are spread evenly over its items (cut[t] .. cut[t+1]). Exposed for tests.
  static std::vector<size_t> balanced_cuts(const std::vector<size_t>& cut, const std::vector<double>& busy);

 private:
  size_t n_ = 0;
  int threads_ = 0;
  int calls_ = 0;
  std::vector<size_t> cut_;  // threads_ + 1 ascending item indices, cut_[0] = 0, cut_.back() = n_
  struct alignas(64) Busy {  // one cache line per thread: no false sharing of the counters
    double s = 0;
  };
  std::vector<Busy> busy_;
};

// The step's balanced loops: the first half-kick (clump quads), the pair rows (blocks of 32
// rows), and the gather with the wall contacts followed by the sums onto clumps with the second
// half-kick, on one cut (clump pairs; the gather takes those pairs' spheres): each thread sums
// onto its clumps the forces it gathered itself, so no barrier between the two and no sphere's
// forces move between the cores (session 25: with a cut each, the gather's and the second
// half's cuts lay ~500 spheres apart in the spreading case). Owned by World (speed only: not
// State, not hashed, not saved).
struct StepSplits {
  LoopSplit first_half, rows, gather_second_half;
};

// Seconds on a monotonic clock (for the threads' loop times).
double loop_clock();

}  // namespace spreadlab
