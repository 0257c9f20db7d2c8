#include "render/render_scale.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace spreadlab::render {

RenderScaleController::RenderScaleController(RenderScaleLimits limits, float initial) : lim_(limits) {
  if (!(lim_.step > 0.f) || !(lim_.min_scale > 0.f) || lim_.min_scale > lim_.max_scale)
    throw std::invalid_argument("RenderScaleController: need 0 < min_scale <= max_scale and step > 0");
  // Integer levels (scale = level * step): no drift from repeated float additions.
  min_level_ = static_cast<int>(std::ceil(lim_.min_scale / lim_.step - 1e-4f));
  max_level_ = std::max(min_level_, static_cast<int>(std::floor(lim_.max_scale / lim_.step + 1e-4f)));
  backoff_ms_ = lim_.backoff_ms;
  reset(initial);
}

int RenderScaleController::level_of(float scale) const {
  return std::clamp(static_cast<int>(std::lround(scale / lim_.step)), min_level_, max_level_);
}

float RenderScaleController::scale() const { return std::min(lim_.max_scale, static_cast<float>(level_) * lim_.step); }

void RenderScaleController::reset(float scale) {
  level_ = level_of(scale);
  window_.clear();
  window_ms_ = 0;
  probe_from_ = -1;
  block_left_ms_ = 0;
  cautious_ = false;
}

void RenderScaleController::set_target_ms(double ms) {
  if (!(ms > 0)) return;
  lim_.target_ms = ms;
  window_.clear();
  window_ms_ = 0;
  probe_from_ = -1;  // what failed for the old target may suit the new one
  block_left_ms_ = 0;
  cautious_ = false;
}

float RenderScaleController::update(double frame_ms) {
  if (!(frame_ms >= 0) || !std::isfinite(frame_ms)) return scale();
  block_left_ms_ = std::max(0.0, block_left_ms_ - frame_ms);
  window_.push_back(frame_ms);
  window_ms_ += frame_ms;
  if (window_ms_ < lim_.hold_ms || static_cast<int>(window_.size()) < lim_.min_samples) return scale();
  // The median: one slow frame (a PNG written, a scene rebuilt) does not move the scale.
  auto mid = window_.begin() + static_cast<std::ptrdiff_t>(window_.size() / 2);
  std::nth_element(window_.begin(), mid, window_.end());
  const double median = *mid;
  window_.clear();
  window_ms_ = 0;
  decide(median);
  return scale();
}

void RenderScaleController::decide(double median_ms) {
  const double target = lim_.target_ms;
  const int before = level_;
  if (median_ms > lim_.slow * target) {
    if (probe_from_ >= 0) {
      // The step up was too much: back to where it was fine, and stay there a while.
      block_left_ms_ = backoff_ms_;
      cautious_ = true;
      backoff_ms_ = std::min(2 * backoff_ms_, lim_.backoff_max_ms);
      level_ = probe_from_;
    } else {
      // As many steps as the scale^2 model asks for (at least one, at most max_steps).
      const double s = static_cast<double>(level_) * lim_.step;
      const double wanted = s * std::sqrt(target / median_ms);
      const int steps = std::clamp(static_cast<int>(std::ceil((s - wanted) / lim_.step - 1e-6)), 1, lim_.max_steps);
      level_ = std::max(min_level_, level_ - steps);
    }
    probe_from_ = -1;
  } else {
    if (probe_from_ >= 0) {  // the step up held
      backoff_ms_ = std::max(lim_.backoff_ms, 0.5 * backoff_ms_);
      cautious_ = false;
    }
    probe_from_ = -1;
    if (block_left_ms_ > 0) return;
    int up = 0;
    const double s = static_cast<double>(level_) * lim_.step;
    const int max_up = cautious_ ? 1 : lim_.max_steps;
    while (up < max_up && level_ + up + 1 <= max_level_) {
      const int next = level_ + up + 1;
      const double ratio = static_cast<double>(next) * lim_.step / s;
      if (median_ms * ratio * ratio >= lim_.fast * target) break;
      ++up;
    }
    if (up > 0) {
      probe_from_ = level_;
      level_ += up;
    }
  }
  if (level_ != before) ++changes_;
}

int scaled_pixels(int full, float scale) {
  return std::max(1, static_cast<int>(std::lround(static_cast<double>(full) * scale)));
}

std::optional<float> parse_render_scale(const std::string& text) {
  if (text == "auto") return std::nullopt;
  size_t used = 0;
  float s = 0;
  try {
    s = std::stof(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !(s >= kMinFixedRenderScale && s <= 1.f))
    throw std::invalid_argument("render scale \"" + text + "\": expected auto or a number in [0.25, 1]");
  return s;
}

}  // namespace spreadlab::render
