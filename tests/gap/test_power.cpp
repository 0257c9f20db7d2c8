// The power study (engine/gap/power.h): the signal estimate on replicate runs built so that
// their means and spreads are known exactly, and the study end to end with an injected
// simulator in which cohesion moves the observables and stiffness moves nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/gap/diagnose.h"
#include "engine/gap/power.h"
#include "engine/gap/selftest.h"
#include "engine/gap/stats.h"
#include "engine/util/errors.h"
#include "tests/gap/fast_scene.h"

using namespace spreadlab;

namespace {

// n runs at one condition whose values of each observable alternate mean -+ a: the mean is
// exact and the sample variance is a^2 n / (n - 1) (n even).
std::vector<gap::RunObservables> alternating(int n, const std::map<std::string, std::pair<double, double>>& mean_a) {
  std::vector<gap::RunObservables> out;
  for (int r = 0; r < n; ++r) {
    gap::RunObservables o;
    o.gap_over_D = 2.0;
    o.speed = 0.08;
    for (const auto& [name, ma] : mean_a) o.scalar[name] = ma.first + (r % 2 ? ma.second : -ma.second);
    out.push_back(o);
  }
  return out;
}

// the design's sigma^2 as power.h states it
double sigma2(double v, double m, int T, int R, double noise) {
  const double se_t = std::max(T > 0 ? std::sqrt(v / T) : 0.0, gap::kTruthRelFloor * std::abs(m));
  const double meas = std::max(noise * std::abs(m), 0.5 * se_t);
  return se_t * se_t + meas * meas + (R > 0 ? v / R : 0.0);
}

}  // namespace

// Two observables: one whose seed spread dominates the design's sigma (coverage: sd 0.05 at a
// mean 0.9), one where the measurement noise and the truth's floor do (solid fraction: sd
// 0.001 at 0.2). Each shift estimate is exact (the alternating patterns), so S, S*, the
// infinite-seed S and the least seed count must be the formulas' values.
TEST(Power, ExactMeansAndSpreadsGiveTheStatedSignalAndSeedCount) {
  const int n = 6;
  const auto base = alternating(n, {{"coverage", {0.9, 0.05}}, {"layer_solid_fraction", {0.2, 0.001}}});
  const auto eff = alternating(n, {{"coverage", {0.81, 0.05}}, {"layer_solid_fraction", {0.206, 0.001}}});
  gap::PowerDesign d;
  d.truth_replicates = 2;
  d.replicates = 3;
  d.noise_rel = 0.03;
  const gap::PowerEstimate e = gap::estimate_power(base, eff, d);
  ASSERT_EQ(e.n_points, 2);
  EXPECT_EQ(e.seeds_base, n);
  EXPECT_EQ(e.seeds_effect, n);
  const double vc = 0.05 * 0.05 * n / (n - 1), vs = 0.001 * 0.001 * n / (n - 1);
  const double tc = vc * 2.0 / n, ts = vs * 2.0 / n;
  const double d2c = 0.09 * 0.09 - tc, d2s = 0.006 * 0.006 - ts;
  auto S = [&](int T, int R) { return d2c / sigma2(vc, 0.9, T, R, 0.03) + d2s / sigma2(vs, 0.2, T, R, 0.03); };
  EXPECT_NEAR(e.signal2, S(2, 3), 1e-12 * S(2, 3));
  EXPECT_NEAR(e.signal2_infinite_seeds, S(0, 0), 1e-12 * S(0, 0));
  EXPECT_DOUBLE_EQ(e.signal2_limit, gap::detectable_signal2(2, 0.8));
  // solid fraction: 3 % of 0.2 = 0.006, so its shift is one measurement sigma whatever the seeds
  for (const auto& p : e.points)
    if (p.key.rfind("layer_solid_fraction", 0) == 0) {
      EXPECT_NEAR(p.sigma, std::sqrt(sigma2(vs, 0.2, 2, 3, 0.03)), 1e-15);
    }
  // the standard error: per point 4 d^2 tau^2 + 2 tau^4 over sigma^4
  auto se = [&](int T, int R) {
    const double sc = sigma2(vc, 0.9, T, R, 0.03), ss = sigma2(vs, 0.2, T, R, 0.03);
    return std::sqrt((4 * d2c * tc + 2 * tc * tc) / (sc * sc) + (4 * d2s * ts + 2 * ts * ts) / (ss * ss));
  };
  EXPECT_NEAR(e.signal2_se, se(2, 3), 1e-12 * se(2, 3));
  ASSERT_EQ(e.at_seeds.size(), 6u);
  EXPECT_EQ(e.at_seeds[2].k, 5);
  EXPECT_NEAR(e.at_seeds[2].signal2, S(5, 5), 1e-12 * S(5, 5));
  EXPECT_NEAR(e.at_seeds[2].se, se(5, 5), 1e-12 * se(5, 5));
  ASSERT_GE(S(0, 0), e.signal2_limit) << "the case must be detectable with enough seeds";
  ASSERT_GT(e.seeds_needed, 1);
  EXPECT_LT(S(e.seeds_needed - 1, e.seeds_needed - 1), e.signal2_limit);
  EXPECT_GE(S(e.seeds_needed, e.seeds_needed), e.signal2_limit);
  // the optimistic count: the least k with S(k) + 1.645 se(k) >= S*, at most the central one
  const int lo = e.seeds_needed_at_least;
  ASSERT_GE(lo, 1);
  EXPECT_LE(lo, e.seeds_needed);
  EXPECT_GE(S(lo, lo) + 1.645 * se(lo, lo), e.signal2_limit);
  if (lo > 1) {
    EXPECT_LT(S(lo - 1, lo - 1) + 1.645 * se(lo - 1, lo - 1), e.signal2_limit);
  }
  std::printf("power: S = %.3f (S* %.3f), infinite seeds %.3f, seeds needed %d\n", e.signal2, e.signal2_limit,
              e.signal2_infinite_seeds, e.seeds_needed);
}

// An effect that moves nothing: the shift estimates are minus their own noise, S < 0, and no
// number of seeds reaches S*.
// The design's observables: only those points count, so an observable the rig does not hold
// adds nothing to S (here the only shifted one); an unknown name is an error of the study.
TEST(Power, OnlyTheObservablesOfTheDesignCount) {
  const int n = 6;
  const auto base = alternating(n, {{"coverage", {0.9, 0.05}}, {"heap_angle_deg", {30.0, 2.0}}});
  const auto eff = alternating(n, {{"coverage", {0.9, 0.05}}, {"heap_angle_deg", {40.0, 2.0}}});
  gap::PowerDesign d;
  const gap::PowerEstimate all = gap::estimate_power(base, eff, d);
  EXPECT_EQ(all.n_points, 2);
  EXPECT_GT(all.signal2, all.signal2_limit);
  d.observables = {"coverage"};
  const gap::PowerEstimate rig = gap::estimate_power(base, eff, d);
  ASSERT_EQ(rig.n_points, 1);
  EXPECT_EQ(rig.points[0].key.rfind("coverage", 0), 0u) << rig.points[0].key;
  EXPECT_LT(rig.signal2, rig.signal2_limit);
}

TEST(Power, NoShiftIsNeverDetectable) {
  const auto base = alternating(4, {{"coverage", {0.9, 0.05}}, {"mass_flow_rate", {2e-6, 2e-7}}});
  const gap::PowerEstimate e = gap::estimate_power(base, base, gap::PowerDesign{});
  EXPECT_LT(e.signal2, 0);
  EXPECT_LT(e.signal2_infinite_seeds, 0);
  EXPECT_EQ(e.seeds_needed, -1);
  EXPECT_GT(e.signal2_se, 0);
}

TEST(Power, OneSeedHasNoSpread) {
  const auto one = alternating(1, {{"coverage", {0.9, 0.05}}});
  EXPECT_THROW(gap::estimate_power(one, one, gap::PowerDesign{}), InputError);
}

namespace {
// cohesion lowers the deposited volume and the coverage (log-linearly) with 4 % seed noise;
// stiffness changes nothing
class CohesionOnly : public gap::Simulator {
 public:
  std::vector<gap::RunObservables> run(const std::vector<scene::Scene>& scenes, const std::string&) override {
    std::vector<gap::RunObservables> out;
    for (const auto& s : scenes) {
      ++runs_;
      const double lc = std::log(s.num("material.cohesion_multiplier"));
      const double g = s.num("blade.gap_over_D");
      std::mt19937_64 rng(static_cast<unsigned long long>(s.integer("run.seed")) * 131 + static_cast<unsigned long long>(g * 10) +
                          static_cast<unsigned long long>(s.num("material.E")));
      std::normal_distribution<double> nd(0, 0.04);
      gap::RunObservables o;
      o.gap_over_D = g;
      o.speed = s.num("blade.speed");
      o.scalar["deposited_volume_per_area"] = 1e-5 * (g - 0.8) * (1 - 0.1 * lc) * (1 + nd(rng));
      o.scalar["coverage"] = (0.95 - 0.05 * lc) * (1 + nd(rng));
      o.scalar["mass_flow_rate"] = 2e-6 * (1 + nd(rng));
      out.push_back(o);
    }
    return out;
  }
  int runs_done() const override { return runs_; }

 private:
  int runs_ = 0;
};
}  // namespace

TEST(Power, StudyFindsTheEffectThatActsAndNotTheOneThatDoesNot) {
  const scene::Scene s = fast_ci_scene();
  gap::PowerOptions o;
  o.effects = gap::parse_effect_list("cohesion,stiffness");
  o.seeds = 8;
  CohesionOnly sim;
  const gap::PowerStudy r = gap::power_study(s, o, sim);
  const auto& rows = r.json["effects"];
  ASSERT_EQ(rows.size(), 4u);  // two strengths each: the ends of the self-test's draw
  const gap::Effect& coh = *gap::find_effect("cohesion");
  EXPECT_DOUBLE_EQ(rows[0]["strength"].get<double>(), gap::strength_towards_far_end(s, coh, 0.5));
  EXPECT_DOUBLE_EQ(rows[1]["strength"].get<double>(), gap::strength_towards_far_end(s, coh, 1.0));
  EXPECT_DOUBLE_EQ(rows[1]["strength"].get<double>(), coh.hi);
  EXPECT_TRUE(rows[1]["detectable"].get<bool>()) << rows[1].dump();
  EXPECT_GT(rows[1]["signal2"].get<double>(), rows[0]["signal2"].get<double>());
  for (int i : {2, 3}) {
    EXPECT_EQ(rows[i]["effect"], "stiffness");
    EXPECT_FALSE(rows[i]["detectable"].get<bool>()) << rows[i].dump();
    // S is noise about 0: within 3 of its standard errors
    EXPECT_LT(std::abs(rows[i]["signal2"].get<double>()), 3 * rows[i]["signal2_se"].get<double>() + 1e-9) << rows[i].dump();
  }
  // baseline + 4 strengths, 8 seeds, 2 gaps
  EXPECT_EQ(sim.runs_done(), 5 * 8 * 2);
  EXPECT_NE(r.markdown.find("| stiffness |"), std::string::npos);
  EXPECT_NE(r.markdown.find("**no**"), std::string::npos);
}

TEST(Power, StudyRejectsBadStrengthsAndSeeds) {
  const scene::Scene s = fast_ci_scene();
  CohesionOnly sim;
  gap::PowerOptions o;
  o.effects = gap::parse_effect_list("cohesion");
  o.strengths = {{"stiff", {3.0}}};
  try {
    gap::power_study(s, o, sim);
    FAIL() << "no error for an unknown effect";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown effect 'stiff'"), std::string::npos) << e.what();
  }
  o.strengths = {{"stiffness", {30.0}}};
  EXPECT_THROW(gap::power_study(s, o, sim), InputError);
  o.strengths = {};
  o.seeds = 1;
  EXPECT_THROW(gap::power_study(s, o, sim), InputError);
  o.seeds = 2;
  o.design.observables = {"coverage", "heap_volume"};
  try {
    gap::power_study(s, o, sim);
    FAIL() << "no error for an unknown observable";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gap power --observables: unknown observable 'heap_volume'"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(sim.runs_done(), 0);
}
