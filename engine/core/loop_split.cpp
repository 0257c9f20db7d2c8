#include "engine/core/loop_split.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace spreadlab {

double loop_clock() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::vector<size_t> LoopSplit::balanced_cuts(const std::vector<size_t>& cut, const std::vector<double>& busy) {
  const size_t threads = cut.size() - 1;
  double total = 0;
  for (size_t t = 0; t < threads; ++t) total += busy[t];
  std::vector<size_t> out = cut;
  if (!(total > 0)) return out;
  // the cumulative time is piecewise linear in the item index: slope busy[t] / items on
  // thread t's range; each inner cut goes where it reaches t / threads of the total
  size_t seg = 0;
  double before = 0;  // time of the segments before seg
  for (size_t k = 1; k < threads; ++k) {
    const double target = total * static_cast<double>(k) / static_cast<double>(threads);
    while (seg + 1 < threads && before + busy[seg] < target) before += busy[seg++];
    const double len = static_cast<double>(cut[seg + 1] - cut[seg]);
    const double frac = busy[seg] > 0 ? std::clamp((target - before) / busy[seg], 0.0, 1.0) : 0.0;
    out[k] = cut[seg] + static_cast<size_t>(std::llround(frac * len));
  }
  for (size_t k = 1; k < threads; ++k) out[k] = std::clamp(out[k], out[k - 1], cut.back());
  return out;
}

void LoopSplit::prepare(size_t n, int threads, bool balance) {
  threads = std::max(1, threads);
  if (n != n_ || threads != threads_) {  // (cut_ always holds threads_ + 1 cuts)
    n_ = n;
    threads_ = threads;
    calls_ = 0;
    cut_.resize(static_cast<size_t>(threads) + 1);
    for (int t = 0; t <= threads; ++t) cut_[static_cast<size_t>(t)] = even_cut(n, t, threads);
    busy_.assign(static_cast<size_t>(threads), Busy{});
    return;
  }
  if (!balance || threads == 1 || ++calls_ < kInterval) return;
  calls_ = 0;
  std::vector<double> busy(busy_.size());
  for (size_t t = 0; t < busy.size(); ++t) busy[t] = busy_[t].s;
  for (Busy& b : busy_) b.s = 0;
  const std::vector<size_t> target = balanced_cuts(cut_, busy);
  // half way there: the times are noisy, and a cut is best approached, not jumped to
  for (size_t k = 1; k + 1 < cut_.size(); ++k) {
    const double c = 0.5 * (static_cast<double>(cut_[k]) + static_cast<double>(target[k]));
    cut_[k] = static_cast<size_t>(std::llround(c));
  }
}

std::pair<size_t, size_t> LoopSplit::range(int t, int threads, size_t n) const {
  if (threads == threads_ && n == n_) return {cut_[static_cast<size_t>(t)], cut_[static_cast<size_t>(t) + 1]};
  return {even_cut(n, t, threads), even_cut(n, t + 1, threads)};
}

void LoopSplit::force_cuts(std::vector<size_t> cuts) {
  cut_ = std::move(cuts);
  threads_ = static_cast<int>(cut_.size()) - 1;
  n_ = cut_.back();
  calls_ = 0;
  busy_.assign(static_cast<size_t>(threads_), Busy{});
}

}  // namespace spreadlab
