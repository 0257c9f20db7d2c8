// The statistics on synthetic responses with known answers: z, the strength fit (linear and
// quadratic responses with noise; the delta chi^2 = 1 interval covers the truth), BIC weights,
// signature correlation.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/gap/stats.h"

using namespace spreadlab::gap;

namespace {
// A response over n observations: m_i(s) = a_i + b_i s + c_i s^2, sampled at the grid; real data
// at s_true with noise sigma.
struct Synthetic {
  Response r;
  std::vector<double> y, sigma;
  std::vector<bool> use;
};
Synthetic make(double s_true, bool quadratic, unsigned seed, int n = 12) {
  std::mt19937_64 g(seed);
  std::normal_distribution<double> nd(0, 1);
  Synthetic S;
  std::vector<double> a(n), b(n), c(n);
  for (int i = 0; i < n; ++i) {
    a[i] = 10 + i;
    b[i] = (i % 3 - 1) * 20.0 + 5;
    c[i] = quadratic ? 30.0 * ((i % 2) ? 1 : -1) : 0.0;
  }
  for (int k = 0; k <= 16; ++k) {
    const double s = 0.3 * k / 16.0;
    std::vector<double> m(n), e(n, 0.05);
    for (int i = 0; i < n; ++i) m[i] = a[i] + b[i] * s + c[i] * s * s;
    S.r.strengths.push_back(s);
    S.r.mean.push_back(m);
    S.r.err.push_back(e);
  }
  for (int i = 0; i < n; ++i) {
    const double sig = 0.2;
    S.y.push_back(a[i] + b[i] * s_true + c[i] * s_true * s_true + sig * nd(g));
    S.sigma.push_back(sig);
    S.use.push_back(true);
  }
  return S;
}
}  // namespace

TEST(Stats, ZScoreCombinesBothUncertainties) {
  EXPECT_DOUBLE_EQ(z_score(10, 3, 2, 4), 8.0 / 5.0);
  EXPECT_DOUBLE_EQ(z_score(1, 0, 1, 0), 0.0);
}

class StrengthFit : public ::testing::TestWithParam<bool> {};  // quadratic?

TEST_P(StrengthFit, RecoversAKnownStrengthFromANoisyResponseAndTheIntervalCoversIt) {
  int covered = 0, trials = 40;
  for (int t = 0; t < trials; ++t) {
    const double truth = 0.04 + 0.22 * t / trials;
    const Synthetic S = make(truth, GetParam(), 100 + t);
    const Fit f = fit_strength(S.r, S.y, S.sigma, S.use);
    EXPECT_NEAR(f.strength, truth, 0.01) << t;
    EXPECT_LE(f.lo, f.strength);
    EXPECT_GE(f.hi, f.strength);
    covered += f.lo <= truth && truth <= f.hi;
    EXPECT_LT(f.chi2, 40.0);  // ~ chi^2 with 11 degrees of freedom
  }
  // delta chi^2 = 1 is a 68 % interval
  EXPECT_GE(covered, 0.45 * trials);
  EXPECT_LE(covered, 0.9 * trials);
}
INSTANTIATE_TEST_SUITE_P(LinearAndQuadratic, StrengthFit, ::testing::Bool());

TEST(Stats, FitAtTheRangeEdgeIsFlaggedAndLogScaleInterpolates) {
  Synthetic S = make(0.3, false, 7);
  for (double& v : S.y) v += 50;  // beyond anything the response reaches
  const Fit f = fit_strength(S.r, S.y, S.sigma, S.use);
  EXPECT_TRUE(f.at_edge);
  Response r;
  r.log_scale = true;
  r.strengths = {1, 4};
  r.mean = {{0.0}, {2.0}};
  r.err = {{0.0}, {0.0}};
  std::vector<double> m, e;
  r.at(2.0, m, e);
  EXPECT_NEAR(m[0], 1.0, 1e-12);  // halfway in log
}

TEST(Stats, BicRanksTheTrueModelFirstAndWeightsSumToOne) {
  // chi^2 of the baseline (0 parameters), a good effect and a poor one (1 parameter each)
  const int n = 20;
  const std::vector<double> b{bic(300, 0, n), bic(18, 1, n), bic(120, 1, n)};
  const auto w = bic_weights(b);
  EXPECT_NEAR(w[0] + w[1] + w[2], 1.0, 1e-12);
  EXPECT_GT(w[1], 0.99);
  // a parameter that buys less than ln n in chi^2 loses to the simpler model
  EXPECT_LT(bic(20 - 0.5 * std::log(n), 1, n), bic(20, 0, n) + std::log(n));
  EXPECT_GT(bic(20 - 0.5 * std::log(n), 1, n), bic(20, 0, n));
}

TEST(Stats, CorrelationOfIdenticalSignaturesIsOne) {
  const std::vector<double> a{1, -2, 3, 0.5}, b{2, -4, 6, 1}, c{-1, 2, 0, 4};
  EXPECT_NEAR(cosine_similarity(a, b), 1.0, 1e-12);
  EXPECT_NEAR(correlation(a, b), 1.0, 1e-12);
  EXPECT_LT(cosine_similarity(a, c), 0.5);
  EXPECT_EQ(cosine_similarity(a, {0, 0, 0, 0}), 0.0);
}

TEST(Stats, PooledSdIsTheRootMeanVariancePerGroupAndFillsMissingPoints) {
  const std::vector<std::string> grp{"a", "a", "b", "a", "b"};
  const std::vector<double> sd{1.0, 7.0, 2.0, std::nan(""), 2.0};
  const auto p = pooled_sd(grp, sd);
  EXPECT_NEAR(p[0], 5.0, 1e-12);  // sqrt((1 + 49) / 2)
  EXPECT_NEAR(p[1], 5.0, 1e-12);
  EXPECT_NEAR(p[3], 5.0, 1e-12);  // a point without its own spread gets the pool
  EXPECT_NEAR(p[2], 2.0, 1e-12);
  EXPECT_NEAR(p[4], 2.0, 1e-12);
}

TEST(Stats, AShrunkVarianceIsEachConditionsOwnPulledTowardItsPoolByThePriorsDegreesOfFreedom) {
  // group a: variances 1 (2 dof) and 4 (8 dof), pool (2 + 32) / 10 = 3.4; group b: one item, and
  // an item without degrees of freedom
  const std::vector<std::string> grp{"a", "a", "b", "b"};
  const std::vector<double> ss{2.0, 32.0, 5.0, 0.0}, dof{2, 8, 5, 0};
  const auto own = shrunk_variance(grp, ss, dof, 0);
  EXPECT_NEAR(own.var[0], 1.0, 1e-12);
  EXPECT_NEAR(own.var[1], 4.0, 1e-12);
  EXPECT_NEAR(own.var[3], 1.0, 1e-12);  // none of its own: the pool
  EXPECT_EQ(own.dof[0], 2.0);
  EXPECT_EQ(own.dof[3], 5.0);
  const auto pooled = shrunk_variance(grp, ss, dof, HUGE_VAL);
  for (size_t i : {0, 1}) {
    EXPECT_NEAR(pooled.var[i], 3.4, 1e-12);
    EXPECT_EQ(pooled.dof[i], 10.0);
  }
  const auto k4 = shrunk_variance(grp, ss, dof, 4);
  EXPECT_NEAR(k4.var[0], (2.0 + 4 * 3.4) / 6.0, 1e-12);  // 2.6: between its own 1 and the pool
  EXPECT_NEAR(k4.var[1], (32.0 + 4 * 3.4) / 12.0, 1e-12);
  EXPECT_EQ(k4.dof[0], 6.0);
  EXPECT_EQ(k4.dof[1], 10.0);  // never more than the pool's own
  const auto none = shrunk_variance({"c"}, {0.0}, {0.0}, 4);
  EXPECT_EQ(none.var[0], 0.0);  // nothing replicated: no variance
}
