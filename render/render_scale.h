// Dynamic resolution: the fraction of the window size the 3-D scene is drawn at, chosen from
// measured frame times. Pure logic (no OpenGL), so it is unit-tested on its own.
//   RenderScaleController c({.target_ms = 50});
//   each frame: scale = c.update(ms_of_the_frame_just_drawn);   // draw the next one at `scale`
// Why it does not oscillate: it decides once per window of `hold_ms` from the window's median
// frame time; it goes down only when the median exceeds the target by `slow`, and up only when
// the frame time predicted one step up (fragment cost ~ scale^2, which over-predicts, as part of
// a frame does not scale) stays under `fast` x target. A step up that turns out too slow is
// undone; then no step up is tried for a back-off time that doubles on each failure, and the
// next try is a single step.
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace spreadlab::render {

struct RenderScaleLimits {
  double target_ms = 50.0;              // frame time to reach (20 fps)
  float min_scale = 0.4f, max_scale = 1.f;
  float step = 0.05f;                   // scales are multiples of it
  double hold_ms = 500.0;               // at most one change per window of this much frame time
  int min_samples = 3;                  // frames a window needs before a decision
  double slow = 1.05;                   // down when median > slow * target
  double fast = 0.90;                   // up when predicted median < fast * target
  int max_steps = 4;                    // steps one change may take
  double backoff_ms = 2000.0;           // first block after a failed step up (doubles, up to max)
  double backoff_max_ms = 32000.0;
};

class RenderScaleController {
 public:
  explicit RenderScaleController(RenderScaleLimits limits = {}, float initial = 1.f);

  // One drawn frame's time (ms, drawn at scale()); returns the scale for the next frame.
  float update(double frame_ms);
  float scale() const;
  int changes() const { return changes_; }  // how often the scale changed (tests, the panel)
  const RenderScaleLimits& limits() const { return lim_; }
  // A new target keeps the current scale and starts a fresh window.
  void set_target_ms(double ms);
  void reset(float scale);

 private:
  int level_of(float scale) const;  // nearest multiple of step within the limits
  void decide(double median_ms);

  RenderScaleLimits lim_;
  int level_ = 0, min_level_ = 0, max_level_ = 0;
  std::vector<double> window_;  // frame times since the last decision
  double window_ms_ = 0;
  int probe_from_ = -1;         // level before the last step up, while it is on trial
  double block_left_ms_ = 0;    // no step up until this much frame time has passed
  double backoff_ms_ = 0;       // the next block
  bool cautious_ = false;       // a step up failed: the next try is one step
  int changes_ = 0;
};

// Whole pixels of a window dimension at `scale` (at least 1).
int scaled_pixels(int full, float scale);

// "auto" (nullopt) or a fixed scale in [min_fixed, 1]; throws std::invalid_argument otherwise.
constexpr float kMinFixedRenderScale = 0.25f;
std::optional<float> parse_render_scale(const std::string& text);

}  // namespace spreadlab::render
