#include "engine/core/skin_tuner.h"

#include <algorithm>

namespace spreadlab {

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
    if (last_cost_ >= 0 && !(cost < last_cost_)) direction_ = -direction_;  // worse: back
    last_cost_ = cost;
    double next = direction_ < 0 ? skin_ / kSkinFactor : skin_ * kSkinFactor;
    if (next < lo_ || next > hi_) {  // a bound: turn round
      direction_ = -direction_;
      next = direction_ < 0 ? skin_ / kSkinFactor : skin_ * kSkinFactor;
    }
    skin_ = std::clamp(next, lo_, hi_);
    seconds_ = 0;
    steps_ = 0;
    ++trials_;
  }
  return skin_;
}

void SkinTuner::add_step(double seconds) {
  if (!in_life_) return;
  life_seconds_ += seconds;
  ++life_steps_;
}

}  // namespace spreadlab
