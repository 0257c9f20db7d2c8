#include "engine/core/skin_tuner.h"

#include <algorithm>

namespace spreadlab {

double SkinTuner::stepped() const { return direction_ < 0 ? skin_ / kSkinFactor : skin_ * kSkinFactor; }

void SkinTuner::start(double skin, double lo, double hi, int64_t trial_steps) {
  *this = SkinTuner{};
  lo_ = lo;
  hi_ = hi;
  skin_ = std::clamp(skin, lo, hi);
  trial_steps_ = std::max<int64_t>(1, trial_steps);
}

double SkinTuner::at_build() {
  if (in_life_) {  // the life that ends here belongs to the trial
    seconds_ += life_seconds_;
    steps_ += life_steps_;
  }
  life_seconds_ = 0;
  life_steps_ = 0;
  in_life_ = true;
  if (steps_ >= trial_steps_) {
    const double cost = seconds_ / static_cast<double>(steps_);
    seconds_ = 0;
    steps_ = 0;
    ++trials_;
    if (hold_ > 0) {  // staying at the better skin: its latest cost is the one to beat
      last_cost_ = cost;
      if (--hold_ > 0) return skin_;
      // the hold is over: on to the skin on its other side
    } else if (last_cost_ >= 0 && !(cost < last_cost_)) {  // worse: back to the skin before, and stay
      direction_ = -direction_;
      hold_ = kSkinHoldTrials;
      skin_ = std::clamp(stepped(), lo_, hi_);
      return skin_;
    } else {
      last_cost_ = cost;
    }
    double next = stepped();
    if (next < lo_ || next > hi_) {  // a bound: turn round
      direction_ = -direction_;
      next = stepped();
    }
    skin_ = std::clamp(next, lo_, hi_);
  }
  return skin_;
}

void SkinTuner::add_step(double seconds) {
  if (!in_life_) return;
  life_seconds_ += seconds;
  ++life_steps_;
}

}  // namespace spreadlab
