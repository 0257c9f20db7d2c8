// The statistics on synthetic responses with known answers: z, the strength fit (linear and
// quadratic responses with noise; the delta chi^2 = 1 interval covers the truth), BIC weights,
// signature correlation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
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

TEST(Stats, HuberMisfitIsQuadraticInsideKAndLinearOutside) {
  EXPECT_DOUBLE_EQ(misfit(1.5, 0), 2.25);
  EXPECT_DOUBLE_EQ(misfit(-7, 0), 49.0);
  EXPECT_DOUBLE_EQ(misfit(1.5, 2), 2.25);
  EXPECT_DOUBLE_EQ(misfit(-2, 2), 4.0);    // continuous at |z| = k
  EXPECT_DOUBLE_EQ(misfit(7, 2), 24.0);    // 2 k |z| - k^2
  EXPECT_DOUBLE_EQ(misfit(-7, 2), 24.0);
}

TEST(Stats, HuberFitIsNotPulledByOneHeavyTailedPoint) {
  // 12 points at s = 0.15, one of them 40 sigma off (a burst in one seed): chi^2 moves the
  // fitted strength by ~0.02 to chase it, Huber's misfit stays within the noise.
  int chi2_off = 0, huber_off = 0;
  for (int t = 0; t < 20; ++t) {
    Synthetic S = make(0.15, false, 300 + t);
    S.y[4] += 40 * S.sigma[4];
    const Fit c = fit_strength(S.r, S.y, S.sigma, S.use, 241, Misfit{});
    const Fit h = fit_strength(S.r, S.y, S.sigma, S.use, 241, Misfit::huber(2.0));
    chi2_off += std::abs(c.strength - 0.15) > 0.005;
    huber_off += std::abs(h.strength - 0.15) > 0.005;
    EXPECT_NEAR(h.strength, 0.15, 0.01) << t;
  }
  EXPECT_GE(chi2_off, 15);
  EXPECT_LE(huber_off, 5);
}

// Student's t misfit against the t density's tabulated values: -2 ln(f(z) / f(0)) with
// f_3(0) = 0.3675526, f_3(2) = 0.0675097, f_3(5) = 0.0042194 (nu = 3), f_10(3) = 0.0114005 /
// f_10(0) = 0.3891084; z^2 where sigma is exact.
TEST(Stats, StudentTMisfitIsMinusTwiceTheLogOfTheTDensityAndZSquaredWhereSigmaIsExact) {
  EXPECT_NEAR(student_t_misfit(2, 3), -2 * std::log(0.0675097 / 0.3675526), 1e-5);
  EXPECT_NEAR(student_t_misfit(-5, 3), -2 * std::log(0.0042194 / 0.3675526), 1e-4);
  EXPECT_NEAR(student_t_misfit(3, 10), -2 * std::log(0.0114005 / 0.3891084), 1e-4);
  EXPECT_LT(student_t_misfit(-5, 3), 0.4 * 25.0);  // a 5-sigma point of a 3-dof sigma weighs < 10, not 25
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_DOUBLE_EQ(student_t_misfit(2.5, inf), 6.25);
  EXPECT_DOUBLE_EQ(student_t_misfit(2.5, 0), 6.25);      // no spread estimated: exact
  EXPECT_NEAR(student_t_misfit(3, 1e7), 9.0, 1e-5);      // the normal limit
  // Welch-Satterthwaite: two equal variances of 3 dof each give 6; an exact part adds none
  // of its own uncertainty (4 / (1/3) = 12); both exact: inf; no second part: the first's own.
  EXPECT_NEAR(welch_dof(1, 3, 1, 3), 6.0, 1e-12);
  EXPECT_NEAR(welch_dof(1, 3, 1, inf), 12.0, 1e-12);
  EXPECT_NEAR(welch_dof(2, 3, 1, 0), 3.0 * 25.0 / 16.0, 1e-12);
  EXPECT_TRUE(std::isinf(welch_dof(1, 0, 1, inf)));
  EXPECT_NEAR(welch_dof(1, 4, 0, 50), 4.0, 1e-12);
  // the Misfit: normal by default, Huber with k, t with the points' degrees of freedom
  EXPECT_DOUBLE_EQ(Misfit{}(0, 5, 1, 1), 25.0);
  EXPECT_DOUBLE_EQ(Misfit::huber(2.0)(0, 5, 1, 1), 16.0);
  Misfit t;
  t.dof_real = {3, 0};
  t.dof_sim = {inf, 0};
  EXPECT_NEAR(t(0, 5, 1, 0), student_t_misfit(5, 3), 1e-12);
  EXPECT_DOUBLE_EQ(t(1, 5, 1, 1), 25.0);  // point 1: both sigmas exact
}

// One point 40 sigma off whose sigma rests on 3 degrees of freedom (a pair of repeats that
// happened to agree): chi^2 chases it, Student's t stays within the noise; with many degrees of
// freedom everywhere the t fit is the chi^2 fit.
TEST(Stats, AStudentTFitIsNotPulledByAPointWhoseSigmaHasFewDegreesOfFreedom) {
  int chi2_off = 0, t_off = 0;
  for (int t = 0; t < 20; ++t) {
    Synthetic S = make(0.15, false, 300 + t);
    S.y[4] += 40 * S.sigma[4];
    Misfit few;
    few.dof_real.assign(S.y.size(), 3.0);
    const Fit c = fit_strength(S.r, S.y, S.sigma, S.use, 241, Misfit{});
    const Fit f = fit_strength(S.r, S.y, S.sigma, S.use, 241, few);
    chi2_off += std::abs(c.strength - 0.15) > 0.005;
    t_off += std::abs(f.strength - 0.15) > 0.005;
    EXPECT_NEAR(f.strength, 0.15, 0.01) << t;
    Synthetic Q = make(0.15, true, 400 + t);
    Misfit many;
    many.dof_real.assign(Q.y.size(), 1e8);
    EXPECT_NEAR(fit_strength(Q.r, Q.y, Q.sigma, Q.use, 241, many).strength,
                fit_strength(Q.r, Q.y, Q.sigma, Q.use, 241, Misfit{}).strength, 1e-4)
        << t;
  }
  EXPECT_GE(chi2_off, 15);
  EXPECT_LE(t_off, 5);
}

// The chi^2 tail against tabulated quantiles (Wilson-Hilferty, within 0.003 for k >= 10).
TEST(Stats, Chi2PValueMatchesTabulatedQuantiles) {
  EXPECT_NEAR(chi2_p_value(50.998, 36), 0.05, 0.003);
  EXPECT_NEAR(chi2_p_value(23.269, 36), 0.95, 0.003);
  EXPECT_NEAR(chi2_p_value(18.307, 10), 0.05, 0.003);
  EXPECT_NEAR(chi2_p_value(36.0, 36), 0.468, 0.005);
  EXPECT_EQ(chi2_p_value(0.0, 36), 1.0);
  EXPECT_EQ(chi2_p_value(5.0, 0), 1.0);
}

// The withheld shrink is scored only where the withheld data show a gap beyond their noise
// (chi^2 0.95 quantile at 14 points: 23.685); without one, a fit over-fits only by opening one.
TEST(Stats, AWithheldShrinkIsJudgedOnlyWhereTheWithheldGapIsBeyondNoise) {
  // within noise: 10.8 -> 9.2 is 15 % against a calibration shrink of 50 %, which the plain rule
  // would call over-fitting; nothing was there to shrink
  const ShrinkVerdict quiet = judge_withheld_shrink(0.5, 10.8, 9.2, 14);
  EXPECT_FALSE(quiet.gap_beyond_noise);
  EXPECT_FALSE(quiet.over_fitting);
  EXPECT_DOUBLE_EQ(quiet.p_before, chi2_p_value(10.8, 14));
  EXPECT_DOUBLE_EQ(quiet.p_after, chi2_p_value(9.2, 14));
  EXPECT_FALSE(judge_withheld_shrink(0.5, 23.0, 23.5, 14).gap_beyond_noise);  // just inside the quantile
  EXPECT_FALSE(judge_withheld_shrink(0.5, 23.0, 23.5, 14).over_fitting);      // after within noise too
  EXPECT_TRUE(judge_withheld_shrink(0.5, 24.5, 10.0, 14).gap_beyond_noise);   // just beyond it
  // within noise before, a gap after: the fit predicts a change the data do not show
  EXPECT_TRUE(judge_withheld_shrink(0.5, 12.0, 40.0, 14).over_fitting);
  EXPECT_FALSE(judge_withheld_shrink(0.5, 30.0, 25.0, 40).over_fitting);  // both within noise at 40 points
  // beyond noise: the plain rule (withheld fraction below half the calibration's, which is >= 30 %)
  EXPECT_FALSE(judge_withheld_shrink(0.6, 55.3, 11.7, 14).over_fitting);  // 79 % against 60 %
  EXPECT_TRUE(judge_withheld_shrink(0.6, 38.3, 31.4, 14).over_fitting);   // 18 % against 60 %
  EXPECT_FALSE(judge_withheld_shrink(0.2, 38.3, 31.4, 14).over_fitting);  // the calibration shrink too small to judge
  EXPECT_FALSE(judge_withheld_shrink(0.5, 0.0, 0.0, 0).gap_beyond_noise);  // nothing withheld
}

// The detection threshold: its closed form, and by Monte Carlo that data with exactly that
// signal beat the baseline's BIC by the 1-parameter penalty in 80 % of draws.
TEST(Stats, DetectableSignalGivesTheStatedPower) {
  const int n = 36;
  const double s2 = detectable_signal2(n);
  const double zp = 0.8416212;
  const double root = (2 * zp + std::sqrt(4 * zp * zp + 4 * std::log(n))) / 2;
  EXPECT_NEAR(s2, root * root, 1e-4);
  EXPECT_GT(detectable_signal2(360), s2);       // more points: a larger BIC penalty
  EXPECT_GT(detectable_signal2(n, 0.95), s2);  // more power: a larger signal
  std::mt19937_64 g(5);
  std::normal_distribution<double> nd(0, 1);
  const double d = std::sqrt(s2 / n);  // the same shift on every point
  int hits = 0;
  const int draws = 20000;
  for (int k = 0; k < draws; ++k) {
    double chi0 = 0, chi1 = 0;
    for (int i = 0; i < n; ++i) {
      const double eps = nd(g);
      chi0 += (d + eps) * (d + eps);  // the baseline against data with the effect
      chi1 += eps * eps;              // the effect's own model
    }
    hits += bic(chi1, 1, n) < bic(chi0, 0, n);
  }
  EXPECT_NEAR(static_cast<double>(hits) / draws, 0.8, 0.015);
}

// Limits on a linear response with known noise: S(s) = n b^2 (s - s0)^2 / sigma^2, so the limit
// is s0 +- sqrt(S* sigma^2 / (n b^2)); the simulation noise is taken out of the signal.
TEST(Stats, DetectionLimitsOfALinearResponse) {
  const int n = 12;
  Response r;
  for (int k = 0; k <= 4; ++k) {
    const double s = -1.0 + 0.5 * k;
    r.strengths.push_back(s);
    r.mean.push_back(std::vector<double>(n, 10.0 + 2.0 * s));
    r.err.push_back(std::vector<double>(n, 0.0));
  }
  const std::vector<double> m0(n, 10.0), e0(n, 0.0), sigma(n, 0.5);
  const std::vector<bool> use(n, true);
  const double s2 = detectable_signal2(n);
  const double want = std::sqrt(s2 * 0.25 / (n * 4.0));
  const DetectionLimits d = detection_limits(r, 0.0, m0, e0, sigma, use, s2, 2001);
  EXPECT_NEAR(d.above, want, 2e-3);
  EXPECT_NEAR(d.below, -want, 2e-3);
  // out of reach within the range: NaN
  const DetectionLimits far = detection_limits(r, 0.0, m0, e0, sigma, use, 1e9);
  EXPECT_TRUE(std::isnan(far.above) && std::isnan(far.below));
  // a flat response whose simulated means differ from the baseline by exactly their own noise
  // carries no signal
  Response flat = r;
  for (auto& m : flat.mean) m.assign(n, 10.3);
  for (auto& e : flat.err) e.assign(n, 0.3);
  EXPECT_NEAR(expected_signal2(flat, 0.7, m0, e0, sigma, use), 0.0, 1e-9);
  EXPECT_TRUE(std::isnan(detection_limits(flat, 0.0, m0, e0, sigma, use, s2).above));
}
