#include <gtest/gtest.h>

#include "engine/analysis/bursts.h"
#include "engine/analysis/segregation.h"
#include "engine/util/errors.h"

using namespace spreadlab::analysis;

TEST(Bursts, OnePeakPerExcursionBelowThreshold) {
  WakeSeries w = parse_wake_csv("t,px\n0,0.5\n1,-1.5\n2,-3\n3,-1.2\n4,0\n5,-0.9\n6,-2\n7,1\n", "wake.csv");
  BurstResult b = analyse_bursts(w);
  ASSERT_EQ(b.peaks.size(), 2u);
  EXPECT_DOUBLE_EQ(b.peaks[0].t, 2);
  EXPECT_DOUBLE_EQ(b.peaks[0].px, -3);
  EXPECT_DOUBLE_EQ(b.peaks[1].t, 6);
  EXPECT_DOUBLE_EQ(b.rate_hz, 2.0 / 7.0);
  EXPECT_DOUBLE_EQ(b.min_px, -3);
  EXPECT_EQ(analyse_bursts(w, -2.5).peaks.size(), 1u);
}

TEST(Bursts, TimeMustIncrease) {
  EXPECT_THROW(parse_wake_csv("t,px\n0,1\n0,2\n", "wake.csv"), spreadlab::InputError);
}

TEST(Bursts, BackwardPartOfTheWake) {
  const WakeDetail d = parse_wake_detail_csv(
      "t,px_back,ux_min_over_U,clumps\n0,0,0,10\n1,-0.5,-0.8,12\n2,-2.5,-3,12\n3,-0.2,-1.5,14\n4,-1.1,-0.9,12\n", "wake_detail.csv");
  const BackwardResult b = analyse_backward(d);
  ASSERT_EQ(b.peaks.peaks.size(), 2u);  // -2.5 at t = 2 and -1.1 at t = 4
  EXPECT_DOUBLE_EQ(b.peaks.peaks[0].px, -2.5);
  EXPECT_DOUBLE_EQ(b.peaks.peaks[1].t, 4);
  EXPECT_DOUBLE_EQ(b.ux_min_over_U, -3);
  EXPECT_DOUBLE_EQ(b.share_faster_than_U, 2.0 / 5.0);
  EXPECT_DOUBLE_EQ(b.mean_clumps, 12);
  const auto j = backward_json(b, 0.5);
  EXPECT_EQ(j["n_peaks"], 2);
  EXPECT_DOUBLE_EQ(j["ux_min_over_U"].get<double>(), -3);
  EXPECT_EQ(restrict_wake_detail(d, 1, 3).size(), 3u);
  // a positive backward sum or speed is not a backward part: a clear error naming the line
  for (const char* bad : {"t,px_back,ux_min_over_U,clumps\n0,0.5,0,1\n", "t,px_back,ux_min_over_U,clumps\n0,0,0.1,1\n",
                          "t,px_back,ux_min_over_U,clumps\n0,0,0,1\n0,0,0,1\n", "t,px_back\n0,0\n"})
    EXPECT_THROW(parse_wake_detail_csv(bad, "wake_detail.csv"), spreadlab::InputError) << bad;
}

TEST(Segregation, VolumeAndNumberFractionsPerClass) {
  Layer l = parse_layer_csv("x,y,z,volume,class\n0,0,0,1,1\n1,0,0,1,1\n2,0,0,2,2\n", "layer.csv");
  Layer h = parse_layer_csv("x,y,z,volume,class\n0,0,0,1,1\n1,0,0,3,2\n", "heap.csv");
  Composition cl = composition(l, "layer"), ch = composition(h, "heap");
  EXPECT_DOUBLE_EQ(cl.classes[1].number_fraction, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(cl.classes[2].volume_fraction, 0.5);
  EXPECT_DOUBLE_EQ(ch.classes[2].volume_fraction, 0.75);
  auto j = segregation_json({cl, ch});
  EXPECT_NEAR(j["volume_fraction_ratio_layer_over_heap"]["2"].get<double>(), 0.5 / 0.75, 1e-12);
  // Window in x.
  EXPECT_DOUBLE_EQ(composition(l, "layer", 10e-6, 0.5, 3).n_total, 2);
}
