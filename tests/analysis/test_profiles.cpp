#include <gtest/gtest.h>

#include <algorithm>

#include "engine/analysis/profiles.h"
#include "engine/util/errors.h"

using namespace spreadlab::analysis;

TEST(Profiles, BeforeBladeBinsOverlapHalf) {
  ProfileAccumulator a = before_blade_accumulator();
  ASSERT_EQ(a.bins(), 11);
  EXPECT_DOUBLE_EQ(a.centre(0), 0.5);
  EXPECT_DOUBLE_EQ(a.centre(10), 5.5);
  a.add(1.2, 0.6);  // in [0.5, 1.5) and [1, 2)
  a.add(1.7, 0.2);  // in [1, 2) and [1.5, 2.5)
  Profile p = a.profile("H_over_D");
  EXPECT_DOUBLE_EQ(p.samples[1], 1);
  EXPECT_DOUBLE_EQ(p.samples[2], 2);
  EXPECT_DOUBLE_EQ(p.samples[3], 1);
  EXPECT_DOUBLE_EQ(p.samples[0], 0);
  EXPECT_DOUBLE_EQ(p.ux_over_U[2], 0.4);
  EXPECT_DOUBLE_EQ(p.ux_over_U[1], 0.6);
  double total = 0;
  for (double s : p.samples) total += s;
  EXPECT_DOUBLE_EQ(total, 4);
}

TEST(Profiles, UnderBladeBinsSideBySide) {
  ProfileAccumulator a = under_blade_accumulator();
  ASSERT_EQ(a.bins(), 20);
  EXPECT_DOUBLE_EQ(a.centre(9), 0.0);   // [-1, 1) spans the tip
  EXPECT_DOUBLE_EQ(a.centre(10), 2.0);
  a.add(0.5, 1.0);
  Profile p = a.profile("l_over_D");
  double total = 0;
  for (double s : p.samples) total += s;
  EXPECT_DOUBLE_EQ(total, 1);
  EXPECT_DOUBLE_EQ(p.samples[9], 1);
}

TEST(Profiles, CsvRoundTrip) {
  ProfileAccumulator a = before_blade_accumulator();
  for (int i = 0; i < 11; ++i) a.add(a.centre(i), 0.1 * i);
  Profile want = a.profile("H_over_D");
  Profile p = parse_profile_csv(a.csv("H_over_D"), "profile_before.csv", "H_over_D");
  ASSERT_EQ(p.pos_over_D.size(), 11u);
  for (int i = 0; i < 11; ++i) {
    EXPECT_NEAR(p.pos_over_D[i], want.pos_over_D[i], 1e-12);
    EXPECT_NEAR(p.ux_over_U[i], want.ux_over_U[i], 1e-9);
    EXPECT_DOUBLE_EQ(p.samples[i], want.samples[i]);
  }
  // a sample at a centre also lies in the next bin (left edges inclusive): bin i holds i-1 and i
  EXPECT_NEAR(p.ux_over_U[3], 0.25, 1e-9);
}

TEST(Profiles, BeforeSummary) {
  Profile p;
  for (int i = 0; i < 11; ++i) {
    const double h = 0.5 + 0.5 * i;
    p.pos_over_D.push_back(h);
    p.ux_over_U.push_back(std::min(0.4 * h, 0.9));
    p.samples.push_back(i == 4 ? 0 : 5);  // an empty bin is ignored
  }
  BeforeBladeSummary s = summarize_before(p, 1.5);
  ASSERT_TRUE(s.ux_at_half_D && s.ux_at_gap && s.band_gradient && s.plateau);
  EXPECT_NEAR(*s.ux_at_half_D, 0.2, 1e-12);
  EXPECT_NEAR(*s.ux_at_gap, 0.6, 1e-12);
  EXPECT_NEAR(*s.band_gradient, 0.4, 1e-12);
  EXPECT_NEAR(*s.plateau, 0.9, 1e-12);
  s = summarize_before(p, 1.25);  // interpolated between the bins at 1.0 and 1.5
  EXPECT_NEAR(*s.ux_at_gap, 0.5, 1e-12);
}

TEST(Profiles, UnderSummaryFindsMaximumAndGradient) {
  Profile p;
  p.coordinate = "l_over_D";
  for (int i = 0; i < 20; ++i) {
    const double l = -18 + 2 * i;
    p.pos_over_D.push_back(l);
    p.ux_over_U.push_back(l <= 2 ? 0.5 + 0.1 * l : 0.7 - 0.01 * (l - 2));
    p.samples.push_back(10);
  }
  UnderBladeSummary s = summarize_under(p);
  EXPECT_DOUBLE_EQ(*s.l_at_max, 2.0);
  EXPECT_NEAR(*s.gradient_at_l1, 0.1, 1e-12);
}

TEST(Profiles, BadFiles) {
  EXPECT_THROW(parse_profile_csv("H_over_D,ux_over_U,samples\n1,0.5,-1\n", "p.csv", "H_over_D"),
               spreadlab::InputError);
  EXPECT_THROW(parse_profile_csv("H_over_D,ux_over_U,samples\n1,0.5,1\n0.5,0.5,1\n", "p.csv", "H_over_D"),
               spreadlab::InputError);
  EXPECT_THROW(parse_profile_csv("l_over_D,ux_over_U\n1,0.5\n", "p.csv", "l_over_D"), spreadlab::InputError);
}
