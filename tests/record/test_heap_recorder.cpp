// The heap recorder (engine/record/heap_recorder.cpp) on built heaps of known slope:
// - a straight slope of 30 degrees behind a flat crest gives 30 degrees (to 1e-9), the crest
//   height and the toe; a clump beyond an empty bin is not part of the heap;
// - a heap of fewer than 4 bins on the slope gives no angle, and no row in heap_angle.csv;
// - the recorder's series survive save and load (checkpoints).
#include <cmath>
#include <memory>
#include <numbers>

#include <gtest/gtest.h>

#include "engine/contact/registry.h"
#include "engine/core/world.h"
#include "engine/record/recorders.h"

using namespace spreadlab;

namespace {

constexpr double kD = 45e-6, kR = 5e-6;

Model spheres() {
  Model m;
  m.materials.push_back(Material{});
  m.law = contact::make_law({});
  ClumpType t;
  t.shape = make_clump_template({{{0, 0, 0}, kR}});
  m.types.push_back(t);
  return m;
}

// One sphere per bin of D/2 ahead of the blade (at x_front = 1 mm), its top at tops[b] D.
std::unique_ptr<World> heap(const std::vector<double>& tops) {
  auto p = std::make_unique<World>(spheres());
  World& w = *p;
  w.state().blade.x_front = 1e-3;
  for (size_t b = 0; b < tops.size(); ++b) {
    if (tops[b] < 0) continue;  // an empty bin
    const double l = (static_cast<double>(b) + 0.5) * 0.5 * kD;
    w.add_clump(0, {1e-3 + l, 0, tops[b] * kD - kR});
    // clumps lower in the bin do not change its surface
    if (tops[b] * kD > 4 * kR) w.add_clump(0, {1e-3 + l, 2 * kR, kR});
  }
  return p;
}

scene::CaseParams params() {
  scene::CaseParams c;
  c.D = kD;
  return c;
}

}  // namespace

TEST(HeapRecorder, StraightThirtyDegreeSlopeBehindAFlatCrestGivesThirtyDegrees) {
  const double tan30 = std::tan(std::numbers::pi / 6);
  std::vector<double> tops;
  for (int b = 0; b < 3; ++b) tops.push_back(10.0);  // the crest against the blade
  for (int b = 3; b < 80; ++b) {
    const double h = 10.0 - (b - 2) * 0.5 * tan30;
    if (h <= 0.3) break;
    tops.push_back(h);
  }
  const size_t toe = tops.size();
  tops.push_back(-1);   // an empty bin ...
  tops.push_back(5.0);  // ... and a clump beyond it: not the heap
  const auto heap_w = heap(tops);
  World& w = *heap_w;
  record::HeapRecorder r;
  r.sample(w.model(), w.state(), params());
  ASSERT_EQ(r.t.size(), 1u);
  EXPECT_NEAR(r.angle_deg[0], 30.0, 1e-9);
  EXPECT_NEAR(r.crest_over_D[0], 10.0, 1e-9);
  EXPECT_EQ(r.toe_over_D[0], 0.5 * static_cast<double>(toe));
  // the 20-80 % band of 10 D: tops in [2, 8] D, i.e. 6 D / tan 30 deg / (D/2) ~ 21 bins
  EXPECT_GE(r.bins[0], 19);
  EXPECT_LE(r.bins[0], 22);
  EXPECT_NE(r.csv().find("\n"), std::string::npos);
  EXPECT_EQ(r.csv().rfind("t,angle_deg,crest_over_D,toe_over_D,bins\n", 0), 0u);
}

TEST(HeapRecorder, TooFewBinsOnTheSlopeGiveNoAngleAndNoRow) {
  const auto hw = heap({6, 6, 5, 4, 3, 2, 1});  // 3 bins in [1.2, 4.8] D: one short
  World& w = *hw;
  record::HeapRecorder r;
  r.sample(w.model(), w.state(), params());
  ASSERT_EQ(r.t.size(), 1u);
  EXPECT_TRUE(std::isnan(r.angle_deg[0]));
  EXPECT_EQ(r.csv(), "t,angle_deg,crest_over_D,toe_over_D,bins\n");
}

TEST(HeapRecorder, SeriesSurviveSaveAndLoad) {
  const auto hw = heap({8, 8, 7, 6, 5, 4, 3, 2, 1});
  World& w = *hw;
  record::HeapRecorder r;
  r.sample(w.model(), w.state(), params());
  w.state().time = 1e-3;
  r.sample(w.model(), w.state(), params());
  std::string bytes;
  r.save(bytes);
  record::HeapRecorder back;
  size_t pos = 0;
  back.load(bytes, pos, "test");
  EXPECT_EQ(pos, bytes.size());
  EXPECT_EQ(back.csv(), r.csv());
  EXPECT_EQ(back.t, r.t);
  EXPECT_NEAR(r.angle_deg[0], std::atan(2.0) * 180 / std::numbers::pi, 1e-9);  // 1 D down per D/2 bin
}
