#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "engine/analysis/patches.h"
#include "engine/util/errors.h"

using namespace spreadlab::analysis;

namespace {
// A dense layer with D = 1: clumps on a 0.5 x 0.3125 grid over x in [0, L), y in [0, 10), each
// of volume 0.1, so every 2 x 1.25 bin holds 16 clumps (1.6), far above the empty threshold
// 0.1 * 2 * 1.25 * (1.5 - 1.0) = 0.125 at gap 1.5. Clumps where hole(x, y) is true are left out.
Layer grid_layer(double L, const std::function<bool(double, double)>& hole) {
  Layer l;
  l.name = "synthetic";
  for (int i = 0; i < static_cast<int>(L * 2); ++i)
    for (int m = 0; m < 32; ++m) {
      const double x = 0.25 + 0.5 * i, y = 0.15625 + 0.3125 * m;
      if (hole(x, y)) continue;
      l.x.push_back(x);
      l.y.push_back(y);
      l.z.push_back(0.5);
      l.volume.push_back(0.1);
    }
  return l;
}

PatchParams params(double L = 40) {
  PatchParams p;
  p.D = 1.0;
  p.gap_over_D = 1.5;
  p.x_from_over_D = 0.0;
  p.x_to_over_D = L;
  p.spread_time_s = 2.0;
  return p;
}
}  // namespace

TEST(Patches, BinCountsFollowTheWindowAndThePeriodicWidth) {
  PatchResult r = analyse_patches(grid_layer(40, [](double, double) { return false; }), params());
  EXPECT_EQ(r.nx, 39);  // floor(40 / 1) - 1 bins of 2 D at stride D
  EXPECT_EQ(r.ny, 16);  // 10 D / 0.625 D
  EXPECT_TRUE(r.patches.empty());
  EXPECT_DOUBLE_EQ(r.coverage, 1.0);
  EXPECT_NEAR(r.solid_fraction_mean, 1.6 / (2 * 1.25 * 1.5), 1e-12);
  EXPECT_NEAR(r.solid_fraction_std, 0.0, 1e-9);
  EXPECT_EQ(r.longest_over_D, 0.0);
}

TEST(Patches, OneClumpCountsInTheFourOverlappingBinsHoldingIt) {
  Layer l;
  l.x = {5.5};
  l.y = {3.0};
  l.z = {0.0};
  l.volume = {1.0};
  PatchResult r = analyse_patches(l, params());
  double total = 0;
  for (double v : r.bin_volume) total += v;
  EXPECT_DOUBLE_EQ(total, 4.0);
  // x bins [4,6) and [5,7); y bins [1.875,3.125) and [2.5,3.75)
  for (int k : {4, 5})
    for (int j : {3, 4}) EXPECT_DOUBLE_EQ(r.bin_volume[k * r.ny + j], 1.0) << k << "," << j;
  EXPECT_DOUBLE_EQ(r.deposited_volume_m3, 1.0);
}

TEST(Patches, HoleInsideGivesOnePatchOfThreeLegendsAndLengthFourD) {
  // hole x in [10, 14), y in [2.1, 4): only y-bin j = 4 ([2.5, 3.75)) loses all its clumps (the
  // grid rows at y = 2.03 and 4.22 stay); x-bins 10, 11, 12.
  PatchResult r = analyse_patches(
      grid_layer(40, [](double x, double y) { return x >= 10 && x < 14 && y >= 2.1 && y < 4; }), params());
  ASSERT_EQ(r.patches.size(), 1u);
  EXPECT_EQ(r.patches[0].legends, 3);
  EXPECT_DOUBLE_EQ(r.patches[0].length_over_D, 4.0);
  EXPECT_DOUBLE_EQ(r.patches[0].x_start_over_D, 10.0);
  EXPECT_FALSE(r.patches[0].touches_window_end);
  EXPECT_EQ(r.legends_x_over_D, (std::vector<double>{10, 11, 12}));
  int empty = 0;
  for (char e : r.empty) empty += e;
  EXPECT_EQ(empty, 3);
  EXPECT_TRUE(r.is_empty(11, 4));
}

TEST(Patches, PatchAcrossThePeriodicYBoundary) {
  // hole y in [9.3, 10) U [0, 0.7): only the wrapping bin j = 15 ([9.375, 10) U [0, 0.625)) is empty.
  PatchResult r = analyse_patches(
      grid_layer(40, [](double x, double y) { return x >= 20 && x < 24 && (y >= 9.3 || y < 0.7); }), params());
  ASSERT_EQ(r.patches.size(), 1u);
  EXPECT_EQ(r.patches[0].legends, 3);
  EXPECT_DOUBLE_EQ(r.patches[0].x_start_over_D, 20.0);
  for (int k = 20; k <= 22; ++k) {
    EXPECT_TRUE(r.is_empty(k, 15));
    EXPECT_FALSE(r.is_empty(k, 0));
    EXPECT_FALSE(r.is_empty(k, 14));
  }
}

TEST(Patches, PeriodicYWrapsClumpsOutsideTheWidth) {
  Layer l;
  l.x = {5.5};
  l.y = {-0.1};  // = 9.9 across the periodic width
  l.z = {0};
  l.volume = {1.0};
  PatchResult r = analyse_patches(l, params());
  EXPECT_DOUBLE_EQ(r.bin_volume[5 * r.ny + 15], 1.0);  // [9.375, 10.625)
  EXPECT_DOUBLE_EQ(r.bin_volume[5 * r.ny + 14], 1.0);  // [8.75, 10)
  EXPECT_DOUBLE_EQ(r.bin_volume[5 * r.ny + 0], 0.0);
}

TEST(Patches, PatchesTouchingTheWindowEndsAreCountedAndFlagged) {
  PatchResult r = analyse_patches(grid_layer(40, [](double x, double) { return x < 3 || x >= 37; }), params());
  ASSERT_EQ(r.patches.size(), 2u);
  EXPECT_EQ(r.patches[0].first_bin, 0);
  EXPECT_EQ(r.patches[0].legends, 2);
  EXPECT_DOUBLE_EQ(r.patches[0].length_over_D, 3.0);
  EXPECT_TRUE(r.patches[0].touches_window_end);
  EXPECT_DOUBLE_EQ(r.patches[1].x_start_over_D, 37.0);
  EXPECT_EQ(r.patches[1].legends, 2);
  EXPECT_TRUE(r.patches[1].touches_window_end);
}

TEST(Patches, ILegendsMakeAPatchOfIPlusOneD) {
  for (int n = 2; n <= 9; ++n) {
    PatchResult r =
        analyse_patches(grid_layer(40, [n](double x, double) { return x >= 15 && x < 15 + n; }), params());
    ASSERT_EQ(r.patches.size(), 1u) << n;
    EXPECT_EQ(r.patches[0].legends, n - 1) << n;
    EXPECT_DOUBLE_EQ(r.patches[0].length_over_D, n) << n;
  }
}

TEST(Patches, FrequencyAndProbabilityPerLength) {
  // Two holes of 3 D and one of 5 D, spread time 2 s.
  PatchResult r = analyse_patches(grid_layer(40, [](double x, double) {
                                    return (x >= 5 && x < 8) || (x >= 15 && x < 18) || (x >= 25 && x < 30);
                                  }),
                                  params());
  ASSERT_EQ(r.patches.size(), 3u);
  nlohmann::json j = patches_json(r);
  EXPECT_DOUBLE_EQ(j["frequency_hz_by_length"]["3.0"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["frequency_hz_by_length"]["5.0"].get<double>(), 0.5);
  EXPECT_NEAR(j["probability_by_length"]["3.0"].get<double>(), 2.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(j["longest_over_D"].get<double>(), 5.0);
  EXPECT_NEAR(j["mean_length_over_D"].get<double>(), 11.0 / 3.0, 1e-12);
  EXPECT_EQ(j["n_patches"].get<int>(), 3);
  EXPECT_EQ(j["bins"]["nx"].get<int>(), 39);
}

TEST(Patches, DefaultSpreadTimeIsWindowOverPaperSpeed) {
  PatchParams p = params();
  p.spread_time_s.reset();
  PatchResult r = analyse_patches(grid_layer(40, [](double, double) { return false; }), p);
  EXPECT_DOUBLE_EQ(r.spread_time_s, 40.0 / 0.08);
}

TEST(Patches, EmptyCriterionThreshold) {
  // Only one clump of volume v: the 4 bins holding it are empty iff v / (2 * 1.25 * 0.5) < 0.1.
  for (double v : {0.12, 0.13}) {
    Layer l = grid_layer(40, [](double x, double) { return x >= 10 && x < 20; });
    l.x.push_back(15.5);
    l.y.push_back(5.0);
    l.z.push_back(0);
    l.volume.push_back(v);
    PatchResult r = analyse_patches(l, params());
    EXPECT_EQ(r.is_empty(14, 7), v < 0.125) << v;
    EXPECT_EQ(r.is_empty(15, 8), v < 0.125) << v;
    EXPECT_TRUE(r.is_empty(14, 2));
  }
}

TEST(Patches, GapAtOrBelowCriticalIsAnError) {
  PatchParams p = params();
  p.gap_over_D = 1.0;
  EXPECT_THROW(analyse_patches(grid_layer(10, [](double, double) { return false; }), p), spreadlab::InputError);
  p.gap_over_D = 0.5;
  EXPECT_THROW(analyse_patches(grid_layer(10, [](double, double) { return false; }), p), spreadlab::InputError);
  p = params(1.5);  // shorter than one bin
  EXPECT_THROW(analyse_patches(grid_layer(10, [](double, double) { return false; }), p), spreadlab::InputError);
}

TEST(Patches, DefaultWindowIsTheClumpsXRange) {
  PatchParams p = params();
  p.x_from_over_D.reset();
  p.x_to_over_D.reset();
  PatchResult r = analyse_patches(grid_layer(40, [](double, double) { return false; }), p);
  EXPECT_DOUBLE_EQ(r.x_from_over_D, 0.25);
  EXPECT_DOUBLE_EQ(r.x_to_over_D, 39.75);
  EXPECT_EQ(r.nx, 38);
}

// A9's mean height: the mean z / D of the clumps whose centres lie in the window (z above the
// base tops); none in the window: NaN, and patches_json leaves the key out.
TEST(Patches, MeanHeightIsTheMeanCentreHeightOfTheWindowsClumpsOverD) {
  Layer l;
  l.x = {1.0, 3.0, 5.0, 45.0};  // the last beyond the window [0, 40]
  l.y = {1.0, 2.0, 3.0, 4.0};
  l.z = {0.4, 0.6, 1.4, 9.0};
  l.volume = {0.1, 0.1, 0.1, 0.1};
  PatchParams p = params();
  p.D = 2.0;  // heights over D: z / 2; the window in D: x in [0, 80] m would take the last too
  p.x_to_over_D = 20.0;
  const PatchResult r = analyse_patches(l, p);
  EXPECT_EQ(r.clumps_in_window, 3);
  EXPECT_NEAR(r.mean_height_over_D, (0.4 + 0.6 + 1.4) / 3 / 2.0, 1e-15);
  EXPECT_NEAR(patches_json(r)["mean_height_over_D"].get<double>(), r.mean_height_over_D, 0);
  Layer none = l;
  none.x = {45.0, 46.0, 47.0, 48.0};
  const PatchResult e = analyse_patches(none, p);
  EXPECT_EQ(e.clumps_in_window, 0);
  EXPECT_TRUE(std::isnan(e.mean_height_over_D));
  EXPECT_FALSE(patches_json(e).contains("mean_height_over_D"));
}
