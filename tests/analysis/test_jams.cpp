#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "engine/analysis/jams.h"
#include "engine/util/errors.h"

using namespace spreadlab::analysis;

namespace {
constexpr double kT0 = 1e-3;
constexpr double kW = 0.01 * kT0;

// One window of 0.01 t0 per character: '0' = no flow, '1'..'9' = that many clumps of 1 kg.
FlowSeries series(const std::string& pattern, double w = kW, bool with_count = false) {
  FlowSeries f;
  f.name = "flow.csv";
  for (size_t i = 0; i < pattern.size(); ++i) {
    f.t_start.push_back(i * w);
    f.t_end.push_back((i + 1) * w);
    f.mass.push_back(pattern[i] - '0');
    if (with_count) f.count.push_back(pattern[i] - '0');
  }
  return f;
}

JamParams params() {
  JamParams p;
  p.t0 = kT0;
  return p;
}
}  // namespace

TEST(Jams, KnownLengths) {
  JamResult r = analyse_jams(series("100100000101"), params());
  ASSERT_EQ(r.jams.size(), 3u);
  EXPECT_EQ(r.jams[0].windows, 2);
  EXPECT_EQ(r.jams[1].windows, 5);
  EXPECT_EQ(r.jams[2].windows, 1);
  EXPECT_NEAR(r.jams[1].duration_s / kT0, 0.05, 1e-12);
  EXPECT_NEAR(r.jams[1].t_start, 4 * kW, 1e-15);
  EXPECT_NEAR(r.max_duration_over_t0, 0.05, 1e-12);
  EXPECT_TRUE(r.censored.empty());
  EXPECT_EQ(r.n_zero_windows, 8);
  // bins of 0.05 t0: durations 0.02 and 0.01 in [0, 0.05), 0.05 in [0.05, 0.1)
  ASSERT_GE(r.histogram.size(), 2u);
  const double T = 12 * kW;
  EXPECT_NEAR(r.spread_time_s, T, 1e-15);
  EXPECT_DOUBLE_EQ(r.histogram[0].count, 2);
  EXPECT_DOUBLE_EQ(r.histogram[1].count, 1);
  EXPECT_NEAR(r.histogram[0].hz, 2 / T, 1e-6);
  nlohmann::json j = jams_json(r);
  EXPECT_EQ(j["n_jams"].get<int>(), 3);
  EXPECT_NEAR(j["window_s"].get<double>(), kW, 1e-15);
}

TEST(Jams, NoJams) {
  JamResult r = analyse_jams(series("1111111111"), params());
  EXPECT_TRUE(r.jams.empty());
  EXPECT_TRUE(r.censored.empty());
  EXPECT_FALSE(r.exp_fit.has_value());
  EXPECT_EQ(r.n_long, 0);
  EXPECT_EQ(jams_json(r)["n_jams"].get<int>(), 0);
}

TEST(Jams, AllZeroIsOneCensoredRun) {
  JamResult r = analyse_jams(series("0000000000"), params());
  EXPECT_TRUE(r.jams.empty());
  ASSERT_EQ(r.censored.size(), 1u);
  EXPECT_EQ(r.censored[0].windows, 10);
  EXPECT_EQ(jams_json(r)["n_censored_jams"].get<int>(), 1);
}

TEST(Jams, RunsTouchingTheSeriesEndsAreCensored) {
  JamResult r = analyse_jams(series("00101000"), params());
  ASSERT_EQ(r.jams.size(), 1u);
  EXPECT_EQ(r.jams[0].windows, 1);
  ASSERT_EQ(r.censored.size(), 2u);
  EXPECT_EQ(r.censored[0].windows, 2);
  EXPECT_EQ(r.censored[1].windows, 3);
  EXPECT_DOUBLE_EQ(r.histogram[0].count, 1);  // censored runs are not in the histogram
}

TEST(Jams, LongJamsAtLeastPointTwoT0) {
  std::string p = "1" + std::string(25, '0') + "1" + std::string(20, '0') + "1" + std::string(19, '0') + "1";
  JamResult r = analyse_jams(series(p), params());
  ASSERT_EQ(r.jams.size(), 3u);
  EXPECT_EQ(r.n_long, 2);
  EXPECT_NEAR(r.max_duration_over_t0, 0.25, 1e-12);
}

TEST(Jams, MergesFinerFileWindows) {
  // 0.005 t0 file windows merged two by two into 0.01 t0: "10 00 00 01 10" -> 1 0 0 1 1
  JamResult r = analyse_jams(series("1000000110", 0.5 * kW), params());
  EXPECT_EQ(r.merge, 2);
  EXPECT_EQ(r.n_windows, 5);
  ASSERT_EQ(r.jams.size(), 1u);
  EXPECT_EQ(r.jams[0].windows, 2);
  JamParams p = params();
  p.window_over_t0 = 0.0075;
  EXPECT_THROW(analyse_jams(series("1000000110", 0.5 * kW), p), spreadlab::InputError);
  p.window_over_t0 = 0.001;  // finer than the file
  EXPECT_THROW(analyse_jams(series("1000000110", 0.5 * kW), p), spreadlab::InputError);
}

TEST(Jams, PoissonClosedFormMatchesEnumeration) {
  // Exact expectation over all 2^N sequences of independent windows, each empty with prob q.
  const int N = 10;
  const double q = 0.37;
  for (int n = 1; n <= N; ++n) {
    double expected = 0;
    for (int bits = 0; bits < (1 << N); ++bits) {
      double prob = 1;
      int zeros = 0;
      for (int i = 0; i < N; ++i) {
        const bool empty = !((bits >> i) & 1);
        prob *= empty ? q : 1 - q;
        zeros += empty;
      }
      int runs = 0;
      for (int i = 0; i < N;) {
        if ((bits >> i) & 1) { ++i; continue; }
        int e = i;
        while (e + 1 < N && !((bits >> (e + 1)) & 1)) ++e;
        if (i > 0 && e < N - 1 && e - i + 1 == n) ++runs;
        i = e + 1;
      }
      expected += prob * runs;
    }
    EXPECT_NEAR(poisson_expected_runs(N, q, n), expected, 1e-12) << n;
  }
}

TEST(Jams, PoissonBaselineUsesTheCountRate) {
  // 20 windows, 10 crossings in total: rate = 10 / (20 w), q = exp(-0.5)
  JamResult r = analyse_jams(series("10101010101010101010", kW, true), params());
  EXPECT_EQ(r.rate_method, "count");
  EXPECT_NEAR(r.rate_per_s, 10 / (20 * kW), 1e-6);
  EXPECT_NEAR(r.q_empty, std::exp(-0.5), 1e-12);
  double total = 0;
  for (int n = 1; n <= 18; ++n) total += (20 - n - 1) * std::pow(1 - std::exp(-0.5), 2) * std::pow(std::exp(-0.5), n);
  EXPECT_NEAR(r.baseline_total, total, 1e-9);
  double hist = 0;
  for (const auto& b : r.baseline) hist += b.count;
  EXPECT_NEAR(hist, total, 1e-7);  // bins stop where the expectation falls below 1e-9
}

TEST(Jams, PoissonBaselineOccupancyRate) {
  JamResult r = analyse_jams(series("1001000110"), params());
  EXPECT_EQ(r.rate_method, "occupancy");
  EXPECT_NEAR(r.q_empty, 0.6, 1e-12);
  EXPECT_NEAR(r.rate_per_s, -std::log(0.6) / kW, 1e-6);
}

TEST(Jams, ExponentialFitRecoversAAndTau) {
  std::vector<double> x, y, w;
  for (int i = 0; i < 8; ++i) {
    x.push_back(0.025 + 0.05 * i);
    y.push_back(150.0 * std::exp(-x.back() / 0.09));
    w.push_back(1 + i % 3);
  }
  auto f = fit_exponential(x, y, w);
  ASSERT_TRUE(f.has_value());
  EXPECT_NEAR(f->A, 150.0, 1e-9);
  EXPECT_NEAR(f->tau, 0.09, 1e-12);
  EXPECT_EQ(f->points, 8);
  EXPECT_FALSE(fit_exponential({0.1}, {1.0}, {1.0}).has_value());
  EXPECT_FALSE(fit_exponential({0.1, 0.2}, {1.0, 2.0}, {1.0, 1.0}).has_value());  // growing
}

TEST(Jams, ParameterErrors) {
  JamParams p = params();
  p.t0 = 0;
  EXPECT_THROW(analyse_jams(series("101"), p), spreadlab::InputError);
  EXPECT_THROW(analyse_jams(FlowSeries{}, params()), spreadlab::InputError);
}
