#include <gtest/gtest.h>

#include "engine/analysis/deposit_fit.h"
#include "engine/util/errors.h"

using namespace spreadlab::analysis;

TEST(DepositFit, RecoversCriticalGapFromExactLinearData) {
  std::vector<double> g{1.5, 2.0, 2.5, 3.0}, v;
  for (double x : g) v.push_back(3e-10 * (x - 1.0));
  DepositFit f = fit_deposit(g, v);
  EXPECT_NEAR(f.delta_c_over_D, 1.0, 1e-9);
  EXPECT_NEAR(f.a, 3e-10, 1e-20);
  EXPECT_NEAR(f.r2, 1.0, 1e-12);
  EXPECT_EQ(f.points, 4);
}

TEST(DepositFit, OtherCriticalGapAndNoisyR2) {
  std::vector<double> g{1.2, 1.8, 2.4}, v{0.4 * (1.2 - 0.7), 0.4 * (1.8 - 0.7), 0.4 * (2.4 - 0.7)};
  EXPECT_NEAR(fit_deposit(g, v).delta_c_over_D, 0.7, 1e-12);
  v[1] += 0.05;
  DepositFit f = fit_deposit(g, v);
  EXPECT_LT(f.r2, 1.0);
  EXPECT_GT(f.r2, 0.5);
}

TEST(DepositFit, NeedsTwoDistinctGaps) {
  EXPECT_THROW(fit_deposit({1.5}, {1.0}), spreadlab::InputError);
  EXPECT_THROW(fit_deposit({1.5, 1.5}, {1.0, 2.0}), spreadlab::InputError);
}
