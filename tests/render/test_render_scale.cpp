// The dynamic-resolution controller (render/render_scale.h) as a pure function: frame times
// in, render scale out. "Plants" model how the frame time depends on the scale.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <vector>

#include "render/render_scale.h"

using spreadlab::render::parse_render_scale;
using spreadlab::render::RenderScaleController;
using spreadlab::render::RenderScaleLimits;
using spreadlab::render::scaled_pixels;

namespace {

// Runs `seconds` of frames whose time is plant(scale); returns the scale after each frame.
std::vector<float> run(RenderScaleController& c, const std::function<double(float)>& plant, double seconds) {
  std::vector<float> scales;
  double t = 0;
  while (t < seconds * 1e3) {
    const double ms = plant(c.scale());
    t += ms;
    scales.push_back(c.update(ms));
  }
  return scales;
}

// Deterministic +-amp relative noise (splitmix-style hash of the frame number).
double noise(uint64_t i, double amp) {
  uint64_t z = (i + 1) * 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  z ^= z >> 31;
  return 1.0 + amp * (2.0 * double(z >> 11) / double(1ull << 53) - 1.0);
}

int changes_in(const std::vector<float>& s, size_t from) {
  int n = 0;
  for (size_t i = from + 1; i < s.size(); ++i) n += s[i] != s[i - 1];
  return n;
}

}  // namespace

TEST(RenderScale, GoesDownWhenFramesAreSlowerThanTheTarget) {
  RenderScaleController c({.target_ms = 50});
  EXPECT_FLOAT_EQ(c.scale(), 1.f);
  // the window's case: a fixed part plus fragment work ~ scale^2, 110 ms at scale 1
  const auto scales = run(c, [](float s) { return 10.0 + 100.0 * s * s; }, 20);
  EXPECT_LT(c.scale(), 1.f);
  EXPECT_LE(10.0 + 100.0 * c.scale() * c.scale(), 50 * 1.05) << "settled at " << c.scale();
  EXPECT_GE(c.scale(), 0.55f);  // not further down than needed (0.63 meets 50 ms)
  // it got there within a few seconds, in steps of 0.05
  EXPECT_LE(changes_in(scales, 0), 6);
  for (float s : scales) EXPECT_NEAR(s / 0.05f, std::round(s / 0.05f), 1e-3);
}

TEST(RenderScale, GoesUpWhenFramesAreFastAndStopsAtTheLimits) {
  RenderScaleController c({.target_ms = 50, .min_scale = 0.4f, .max_scale = 1.f}, 0.4f);
  EXPECT_FLOAT_EQ(c.scale(), 0.4f);
  run(c, [](float) { return 8.0; }, 10);
  EXPECT_FLOAT_EQ(c.scale(), 1.f);  // fast at any scale: full resolution
  run(c, [](float) { return 500.0; }, 30);
  EXPECT_FLOAT_EQ(c.scale(), 0.4f);  // hopeless: the lower limit, not below
  // limits that are not multiples of the step round inwards
  RenderScaleController odd({.min_scale = 0.33f, .max_scale = 0.97f});
  EXPECT_FLOAT_EQ(odd.scale(), 0.95f);
  run(odd, [](float) { return 500.0; }, 30);
  EXPECT_FLOAT_EQ(odd.scale(), 0.35f);
}

TEST(RenderScale, ASteadyFrameTimeGivesASteadyScale) {
  // a constant frame time at the target, under it, or just over the hysteresis band
  for (double ms : {50.0, 40.0, 20.0}) {
    RenderScaleController c({.target_ms = 50}, 0.7f);
    const auto scales = run(c, [&](float) { return ms; }, 30);
    EXPECT_LE(changes_in(scales, scales.size() / 3), 0) << ms << " ms";
  }
  // a plant with noise: it settles and then stays, no see-saw
  RenderScaleController c({.target_ms = 50});
  uint64_t frame = 0;
  const auto scales = run(c, [&](float s) { return (10.0 + 100.0 * s * s) * noise(frame++, 0.15); }, 60);
  EXPECT_LE(changes_in(scales, scales.size() / 3), 1) << "settled at " << c.scale();
  // one slow frame (a PNG written) in a window changes nothing: the median decides
  RenderScaleController d({.target_ms = 50}, 0.6f);
  for (int i = 0; i < 40; ++i) d.update(i == 5 ? 900.0 : 30.0);
  EXPECT_GE(d.scale(), 0.6f);
}

TEST(RenderScale, AStepUpThatTurnsOutTooSlowIsUndoneAndNotRetriedAtOnce) {
  // the scale^2 model says one step up is fine, but the real cost jumps above 0.6 (a cliff)
  RenderScaleController c({.target_ms = 50}, 0.6f);
  const auto cliff = [](float s) { return s > 0.61f ? 80.0 : 25.0; };
  const auto scales = run(c, cliff, 60);
  int above = 0;
  for (float s : scales) above += s > 0.61f;
  EXPECT_LT(double(above) / double(scales.size()), 0.15) << "too long above the cliff";
  // each failed try doubles the wait: few tries in a minute
  EXPECT_LE(changes_in(scales, 0), 12);
  EXPECT_NEAR(scales.back(), 0.6f, 1e-6);
}

TEST(RenderScale, ANewTargetIsFollowed) {
  RenderScaleController c({.target_ms = 50});
  const auto plant = [](float s) { return 10.0 + 100.0 * s * s; };
  run(c, plant, 20);
  const float at20fps = c.scale();
  c.set_target_ms(1000.0 / 8.0);  // 8 fps: room for full resolution (110 ms)
  run(c, plant, 20);
  EXPECT_GT(c.scale(), at20fps);
  EXPECT_FLOAT_EQ(c.scale(), 1.f);
}

TEST(RenderScale, ScaledPixelsAndParsing) {
  EXPECT_EQ(scaled_pixels(1280, 0.5f), 640);
  EXPECT_EQ(scaled_pixels(720, 0.65f), 468);
  EXPECT_EQ(scaled_pixels(3, 0.1f), 1);  // never empty
  EXPECT_FALSE(parse_render_scale("auto").has_value());
  EXPECT_FLOAT_EQ(*parse_render_scale("0.5"), 0.5f);
  EXPECT_FLOAT_EQ(*parse_render_scale("1"), 1.f);
  for (const char* bad : {"0.1", "1.5", "half", "0.5x", ""}) EXPECT_THROW(parse_render_scale(bad), std::invalid_argument) << bad;
  EXPECT_THROW(RenderScaleController({.min_scale = 0.9f, .max_scale = 0.5f}), std::invalid_argument);
}
