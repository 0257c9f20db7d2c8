// End to end diagnose and selftest with an injected analytic simulator (the engine is not
// run): the observables are known functions of the cohesion multiplier, the rolling friction
// and the gap, plus seeded noise.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <set>

#include "engine/gap/diagnose.h"
#include "engine/gap/selftest.h"
#include "engine/util/errors.h"
#include "tests/gap/fast_scene.h"

using namespace spreadlab;

namespace {

scene::Scene base() { return fast_ci_scene(); }

// Observables as functions of (log cohesion c, rolling r, gap g). `identical`: rolling has the
// same signature as cohesion (r = 0.1 acts like log c = 1).
class Mock : public gap::Simulator {
 public:
  explicit Mock(bool identical = false, double noise = 0.01) : identical_(identical), noise_(noise) {}
  std::vector<gap::RunObservables> run(const std::vector<scene::Scene>& scenes, const std::string&) override {
    std::vector<gap::RunObservables> out;
    for (const auto& s : scenes) {
      ++runs_;
      const double lc = std::log(s.num("material.cohesion_multiplier"));
      const double r = s.num("material.rolling_friction");
      const double g = s.num("blade.gap_over_D");
      std::mt19937_64 rng(static_cast<unsigned long long>(s.integer("run.seed")) * 977 + static_cast<unsigned long long>(g * 100));
      std::normal_distribution<double> nd(0, 1);
      auto n = [&](double scale) { return 1.0 + noise_ * nd(rng) * scale; };
      const double x = identical_ ? lc + 10 * r : lc;
      const double y = identical_ ? 0 : r;
      gap::RunObservables o;
      o.gap_over_D = g;
      o.speed = s.num("blade.speed");
      o.scalar["jam_frequency_hz"] = (100 + 60 * x * 3 / g + 50 * y) * n(1);
      o.scalar["deposited_volume_per_area"] = 1e-5 * (g - 0.8) * (1 - 0.08 * x - 0.5 * y) * n(1);
      o.scalar["coverage"] = (0.95 - 0.03 * x / g + 0.2 * y) * n(0.3);
      o.scalar["mean_patch_length_over_D"] = (2 + 0.6 * x + 1 * y * y * 100) * n(1);
      o.scalar["mass_flow_rate"] = 1e-6 * (1 - 0.1 * x + 2 * y) * n(1);
      o.scalar["layer_solid_fraction"] = (0.4 - 0.02 * x - 0.3 * y) * n(0.5);
      out.push_back(o);
    }
    return out;
  }
  int runs_done() const override { return runs_; }

 private:
  bool identical_;
  double noise_;
  int runs_ = 0;
};

gap::Observations truth(Mock& m, const scene::Scene& s, const std::vector<double>& gaps) {
  std::vector<scene::Scene> sc;
  for (double g : gaps)
    for (int r = 0; r < 3; ++r) sc.push_back(gap::condition_scene(s, g, 0.08, 5000 + r));
  return gap::synthetic_observations(m.run(sc, "truth"), 0.02, 3);
}

// Data at gap 2.0 D made with some of both effects, so that either alone explains part of the
// gap (with 2 seeds per response point about equally: chi^2 23.5 and 24.3 against the
// baseline's 42.6, the noise pooled over every replicated simulation).
gap::Observations both_effects_truth(Mock& m, const scene::Scene& s) {
  const scene::Scene both = gap::with_effect(gap::with_effect(s, *gap::find_effect("cohesion"), 3.0),
                                             *gap::find_effect("rolling_resistance"), 0.1);
  return truth(m, both, {2.0});
}

std::vector<const gap::Effect*> two() { return gap::parse_effect_list("cohesion,rolling_resistance"); }

}  // namespace

TEST(Diagnose, TwoEffectsOneConditionBlamesCohesionRecoversItsStrengthAndShrinksTheGap) {
  Mock sim;
  const scene::Scene s = base();
  const auto real = truth(sim, gap::with_effect(s, *gap::find_effect("cohesion"), 4.0), {2.0});
  gap::DiagnoseOptions o;
  o.effects = two();
  o.grid_points = 4;
  o.baseline_replicates = 3;
  const gap::Diagnosis d = gap::diagnose(real, s, o, sim);
  EXPECT_EQ(d.best_effect, "cohesion");
  const auto& ci = d.report["best_strength_ci"];
  EXPECT_NEAR(d.best_strength, 4.0, 0.6);
  EXPECT_LT(ci[0].get<double>(), ci[1].get<double>());
  EXPECT_TRUE(d.confounded_with.empty());
  const auto& sh = d.report["shrink"];
  EXPECT_GT(sh["calibration"]["fraction"].get<double>(), 0.8);
  ASSERT_TRUE(sh["withheld"].is_object());  // one condition: every other observable is withheld
  EXPECT_GT(sh["withheld"]["fraction"].get<double>(), 0.7);
  EXPECT_FALSE(sh["over_fitting"].get<bool>());
  EXPECT_GT(d.report["chi2_baseline"].get<double>(), 50.0);
  EXPECT_EQ(d.report["attribution"][0]["effect"], "cohesion");
  EXPECT_GT(d.report["attribution"][0]["weight"].get<double>(), 0.9);
  // localisation: ranked by |z|
  const auto& loc = d.report["localization"];
  for (size_t i = 1; i < loc.size(); ++i)
    EXPECT_GE(std::abs(loc[i - 1]["z"].get<double>()), std::abs(loc[i]["z"].get<double>()));
  // outputs
  std::vector<std::string> names;
  for (const auto& f : d.files.files) names.push_back(f.name);
  for (const char* want : {"gap_report.json", "report.md", "gap_map.png", "attribution.png"})
    EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
  EXPECT_NE(d.markdown.find("Where does the gap lie"), std::string::npos);
}

// Data made with cohesion x 4 at 2.0 D, one point of which (the mass flow) lies 12 sigma high
// on a sigma from a spread of 1 degree of freedom (two repeats that happened to agree); rolling
// resistance raises the mass flow. chi^2 lets that one point pull the fit; Student's t, told
// the point's sigma_dof, weighs it as the 1-dof estimate it is and names cohesion.
TEST(Diagnose, StudentTWeighsAFewRepeatSigmaAsTheEstimateItIs) {
  Mock sim;
  const scene::Scene s = base();
  auto real = truth(sim, gap::with_effect(s, *gap::find_effect("cohesion"), 4.0), {2.0});
  bool found = false;
  for (auto& ob : real.items) {
    ob.sigma_dof = 100;  // the other points' sigmas are well known
    if (ob.observable == "mass_flow_rate") {
      ob.value += 12 * ob.sigma;
      ob.sigma_dof = 1;
      found = true;
    }
  }
  ASSERT_TRUE(found);
  gap::DiagnoseOptions o;
  o.effects = two();
  o.grid_points = 4;
  const gap::Diagnosis normal = gap::diagnose(real, s, o, sim);
  o.student_t = true;
  const gap::Diagnosis t = gap::diagnose(real, s, o, sim);
  EXPECT_EQ(t.best_effect, "cohesion");
  EXPECT_NEAR(t.best_strength, 4.0, 0.6);
  EXPECT_NE(t.report["attribution_misfit"].get<std::string>().find("Student"), std::string::npos);
  EXPECT_EQ(normal.report["attribution_misfit"], "chi^2");
  // chi^2 follows the one point: it blames rolling resistance (0.07 in this mock)
  EXPECT_EQ(normal.best_effect, "rolling_resistance") << normal.best_strength;
  // localisation and shrink stay chi^2: the same in both
  EXPECT_EQ(normal.report["chi2_baseline"], t.report["chi2_baseline"]);
}

TEST(Diagnose, NoHiddenEffectMeansNoneBeatsTheBaseline) {
  Mock sim;
  const scene::Scene s = base();
  const auto real = truth(sim, s, {2.0});
  gap::DiagnoseOptions o;
  o.effects = two();
  const gap::Diagnosis d = gap::diagnose(real, s, o, sim);
  EXPECT_EQ(d.best_effect, "none");
  // the data agree with the model within their noise, and the report says so
  EXPECT_GT(d.report["noise"]["p_value"].get<double>(), 0.05);
  EXPECT_TRUE(d.report["noise"]["within_noise"].get<bool>());
  EXPECT_NE(d.markdown.find("the model agrees with the data within their noise"), std::string::npos);
  EXPECT_NE(d.markdown.find("there is no gap to explain"), std::string::npos);
}

// The detection limits: the mock's cohesion response is strong, so the limit above the
// baseline lies inside the range; data made beyond it are named, data made well inside it are
// not, and the report's limit is where the signal reaches the threshold.
TEST(Diagnose, DetectionLimitsSeparateVisibleFromInvisibleStrengths) {
  Mock sim;
  const scene::Scene s = base();
  gap::DiagnoseOptions o;
  o.effects = gap::parse_effect_list("cohesion");
  o.grid_points = 3;
  const auto strong = truth(sim, gap::with_effect(s, *gap::find_effect("cohesion"), 4.0), {1.5, 2.5});
  const gap::Diagnosis d = gap::diagnose(strong, s, o, sim);
  EXPECT_EQ(d.best_effect, "cohesion");
  EXPECT_FALSE(d.report["noise"]["within_noise"].get<bool>());
  const auto& a = d.report["attribution"][0];
  ASSERT_EQ(a["effect"], "cohesion");
  ASSERT_TRUE(a["detectable_above"].is_number());
  const double limit = a["detectable_above"];
  EXPECT_GT(limit, 1.0);
  EXPECT_LT(limit, 4.0);
  EXPECT_NE(d.markdown.find("Detection limits of these data"), std::string::npos);
  // a strength a tenth of the way (in log) to the limit is invisible: "none"
  const double faint = std::exp(0.1 * std::log(limit));
  const auto weak = truth(sim, gap::with_effect(s, *gap::find_effect("cohesion"), faint), {1.5, 2.5});
  EXPECT_EQ(gap::diagnose(weak, s, o, sim).best_effect, "none");
}

TEST(Diagnose, IdenticalSignaturesAreReportedAsConfounded) {
  Mock sim(true);
  const scene::Scene s = base();
  const auto real = truth(sim, gap::with_effect(s, *gap::find_effect("rolling_resistance"), 0.15), {2.0});
  gap::DiagnoseOptions o;
  o.effects = two();
  o.grid_points = 4;
  const gap::Diagnosis d = gap::diagnose(real, s, o, sim);
  ASSERT_NE(d.best_effect, "none");
  ASSERT_EQ(d.confounded_with.size(), 1u);
  const std::string other = d.best_effect == "cohesion" ? "rolling_resistance" : "cohesion";
  EXPECT_EQ(d.confounded_with[0], other);
}

// Near-ties: a candidate whose fit is within tie_delta_chi2 of the blamed one's is reported as
// not distinguished even where its signature differs; one beyond it is not. The mock is seeded
// by the scene, so the same data give the same fits and the threshold can be set either side
// of the measured delta chi^2.
// A simulator whose replicate spread is known exactly: seed offset r = 0, 1, 2 of a group gives
// value + d (r - 1), so each group of three seeds has sd d: d_base for the baseline (cohesion x1,
// no rolling), d_eff for every effect strength.
class KnownSpread : public gap::Simulator {
 public:
  KnownSpread(double d_base, double d_eff) : db_(d_base), de_(d_eff) {}
  std::vector<gap::RunObservables> run(const std::vector<scene::Scene>& scenes, const std::string&) override {
    std::vector<gap::RunObservables> out;
    for (const auto& s : scenes) {
      const double lc = std::log(s.num("material.cohesion_multiplier")), r = s.num("material.rolling_friction");
      const bool at_base = std::abs(lc) < 1e-12 && r == 0;
      const double off = static_cast<double>((s.integer("run.seed") - 1) % 1000) - 1.0;  // -1, 0, +1
      gap::RunObservables o;
      o.gap_over_D = s.num("blade.gap_over_D");
      o.speed = s.num("blade.speed");
      o.scalar["layer_solid_fraction"] = 0.4 - 0.02 * lc - 0.3 * r + (at_base ? db_ : de_) * off;
      o.scalar["coverage"] = 0.9 - 0.01 * lc + 0.2 * r + (at_base ? db_ : de_) * off;
      out.push_back(o);
    }
    return out;
  }

 private:
  double db_, de_;
};

TEST(Diagnose, SimulationNoisePoolsEveryReplicatedGroupWeightedByDegreesOfFreedom) {
  const scene::Scene s = base();
  gap::Observations real;
  for (const char* ob : {"layer_solid_fraction", "coverage"})
    for (double gp : {1.5, 2.5}) {
      gap::Observation o;
      o.observable = ob;
      o.gap_over_D = gp;
      o.speed = 0.08;
      o.value = std::string(ob) == "coverage" ? 0.88 : 0.38;
      o.sigma = 0.02;
      real.items.push_back(o);
    }
  gap::DiagnoseOptions o;
  o.effects = two();  // cohesion x 0.5, 2.83, 8 and rolling 0.15, 0.3 besides the baseline
  o.grid_points = 2;
  o.replicates = 3;
  o.baseline_replicates = 3;
  o.withhold = "gap_over_D=2.5";  // the responses run on 1.5 D only
  o.confirm_candidates = 0;
  o.resimulate_shrink = false;
  o.noise_pool_dof = HUGE_VAL;  // pooled over the conditions first
  const double db = 0.01, de = 0.04;
  KnownSpread sim(db, de);
  auto sim_sigma = [&](const gap::Diagnosis& d) {
    std::vector<double> v;
    for (const auto& l : d.report["localization"]) v.push_back(l["sim_sigma"].get<double>());
    return v;
  };
  // degrees of freedom per observable: the baseline 2 per condition x 2 conditions = 4, the
  // responses 2 per strength x 5 strengths x 1 calibration condition = 10
  const double pooled = std::sqrt((4 * db * db + 10 * de * de) / 14.0);
  const gap::Diagnosis d = gap::diagnose(real, s, o, sim);
  for (double e : sim_sigma(d)) EXPECT_NEAR(e, pooled / std::sqrt(3.0), 1e-12);
  EXPECT_EQ(d.report["noise_degrees_of_freedom_min"].get<double>(), 14.0);
  o.noise_from_responses = false;  // the baseline's seeds alone
  const gap::Diagnosis d0 = gap::diagnose(real, s, o, sim);
  for (double e : sim_sigma(d0)) EXPECT_NEAR(e, db / std::sqrt(3.0), 1e-12);
  EXPECT_EQ(d0.report["noise_degrees_of_freedom_min"].get<double>(), 4.0);
  o.noise_pool_dof = 0;  // per condition: 1.5 D pools its responses, 2.5 D has the baseline only
  o.noise_from_responses = true;
  const gap::Diagnosis d1 = gap::diagnose(real, s, o, sim);  // kept: the loop reads into it
  for (const auto& l : d1.report["localization"])
    EXPECT_NEAR(l["sim_sigma"].get<double>(),
                (l["gap_over_D"].get<double>() < 2 ? std::sqrt((2 * db * db + 10 * de * de) / 12.0) : db) / std::sqrt(3.0), 1e-12);
  o.noise_pool_dof = 6;  // each condition's own, shrunk toward the pool worth 6 degrees of freedom
  const gap::Diagnosis d2 = gap::diagnose(real, s, o, sim);
  const double V = pooled * pooled;
  for (const auto& l : d2.report["localization"])
    EXPECT_NEAR(l["sim_sigma"].get<double>(),
                std::sqrt(l["gap_over_D"].get<double>() < 2 ? (2 * db * db + 10 * de * de + 6 * V) / 18.0 : (2 * db * db + 6 * V) / 8.0) /
                    std::sqrt(3.0),
                1e-12);
  EXPECT_EQ(d2.report["noise_degrees_of_freedom_min"].get<double>(), 8.0);  // 2.5 D: 2 + 6
}

// An observation that gives its repeats n is known no better than the model's seed scatter
// allows: its sigma is raised to sd / sqrt(n) where smaller; one without n keeps its sigma.
TEST(Diagnose, TheRealMeansSigmaIsAtLeastTheModelsSeedScatterOverTheRootOfItsRepeats) {
  const scene::Scene s = base();
  gap::Observations real;
  for (int n : {0, 2, 400})
    for (double gp : {1.5, 2.5}) {
      gap::Observation o;
      o.observable = n == 0 ? "layer_solid_fraction" : n == 2 ? "coverage" : "patch_frequency_hz";
      o.gap_over_D = gp;
      o.speed = 0.08;
      o.value = 0.5;
      o.sigma = 0.001;
      o.n = n;
      real.items.push_back(o);
    }
  gap::DiagnoseOptions o;
  o.effects = two();
  o.grid_points = 2;
  o.replicates = 3;
  o.withhold = "gap_over_D=2.5";
  o.confirm_candidates = 0;
  o.resimulate_shrink = false;
  o.noise_pool_dof = HUGE_VAL;  // one sd per observable, known in closed form
  o.real_sampling_floor = true;
  const double d = 0.04;
  KnownSpread sim(d, d);  // coverage has sd d everywhere; patch_frequency_hz is not simulated
  auto sigma_of = [](const gap::Diagnosis& dg, const std::string& obs) {
    std::vector<double> v;
    for (const auto& l : dg.report["localization"])
      if (l["observable"] == obs) v.push_back(l["sigma"].get<double>());
    return v;
  };
  const gap::Diagnosis on = gap::diagnose(real, s, o, sim);
  for (double v : sigma_of(on, "coverage")) EXPECT_NEAR(v, d / std::sqrt(2.0), 1e-12);
  for (double v : sigma_of(on, "layer_solid_fraction")) EXPECT_EQ(v, 0.001);  // no n: as given
  EXPECT_EQ(sigma_of(on, "coverage").size(), 2u);
  EXPECT_NE(on.report["real_sampling_floor"].get<std::string>().find("(2 observations raised)"), std::string::npos);
  o.real_sampling_floor = false;
  const gap::Diagnosis off = gap::diagnose(real, s, o, sim);
  for (double v : sigma_of(off, "coverage")) EXPECT_EQ(v, 0.001);
  EXPECT_EQ(off.report["real_sampling_floor"], "off");
}

// The two tie tests' options: two candidates on a fine grid, two seeds, the fits alone decide
// (no confirmation), both tie rules off.
gap::DiagnoseOptions untied_fit_options() {
  gap::DiagnoseOptions o;
  o.effects = two();
  o.grid_points = 4;
  o.replicates = 2;          // the responses these numbers come from
  o.confirm_candidates = 0;  // the fits alone decide here
  o.tie_delta_chi2 = 0;      // off: the two signatures differ, nothing confounded
  o.tie_sigmas = 0;
  return o;
}

TEST(Diagnose, NearTiedFitsAreReportedAsNotDistinguishedAndOnlyWithinTheThreshold) {
  Mock sim;
  const scene::Scene s = base();
  const auto real = both_effects_truth(sim, s);
  gap::DiagnoseOptions o = untied_fit_options();
  const gap::Diagnosis d0 = gap::diagnose(real, s, o, sim);
  // which of the two wins the near-tie is the noise's choice; the rule must report the other
  ASSERT_TRUE(d0.best_effect == "rolling_resistance" || d0.best_effect == "cohesion") << d0.best_effect;
  EXPECT_TRUE(d0.confounded_with.empty());
  const std::string other = d0.best_effect == "cohesion" ? "rolling_resistance" : "cohesion";
  double best_chi2 = 0, other_chi2 = 0, base_chi2 = 0;
  for (const auto& a : d0.report["attribution"]) {
    if (a["effect"] == "none") base_chi2 = a["chi2"];
    if (a["effect"] == d0.best_effect) best_chi2 = a["chi2"];
    if (a["effect"] == other) other_chi2 = a["chi2"];
  }
  const double dchi2 = other_chi2 - best_chi2;
  std::printf("near-tie test: chi2 %s %.4g, %s %.4g, baseline %.4g\n", d0.best_effect.c_str(), best_chi2,
              other.c_str(), other_chi2, base_chi2);
  ASSERT_GT(dchi2, 0.0);
  o.tie_delta_chi2 = 0.99 * dchi2;  // just short of the other's fit
  EXPECT_TRUE(gap::diagnose(real, s, o, sim).confounded_with.empty());
  o.tie_delta_chi2 = 1.01 * dchi2;  // just beyond: the other is reported beside the best, with why
  const gap::Diagnosis d1 = gap::diagnose(real, s, o, sim);
  EXPECT_EQ(d1.best_effect, d0.best_effect);
  ASSERT_EQ(d1.confounded_with.size(), 1u);
  EXPECT_EQ(d1.confounded_with[0], other);
  ASSERT_EQ(d1.report["confounding"].size(), 1u);
  EXPECT_EQ(d1.report["confounding"][0]["reason"], "near-tied fit");
  EXPECT_NEAR(d1.report["confounding"][0]["delta_chi2"].get<double>(), dchi2, 1e-9 * std::abs(dchi2) + 1e-12);
  EXPECT_LT(d1.report["confounding"][0]["signature_correlation"].get<double>(), o.confound_correlation);
  EXPECT_NE(d1.markdown.find("not distinguished from"), std::string::npos);
  // the default rule (delta chi^2 <= 2) ties them too
  EXPECT_LT(dchi2, 2.0);
  o.tie_delta_chi2 = gap::DiagnoseOptions{}.tie_delta_chi2;
  EXPECT_EQ(gap::diagnose(real, s, o, sim).confounded_with.size(), 1u);
}

// The noise-aware tie (tie_sigmas): with the fixed delta off, the other candidate is tied exactly
// when its delta chi^2 is within tie_sigmas standard deviations of the difference's noise,
// which the report gives (delta_chi2_sd); that sd is the responses' scatter of the two chi^2
// (sum 4 r^2 e^2 / S^4 each, e^2 < S^2), so it lies in (0, 2 sqrt(chi2_best + chi2_other)).
TEST(Diagnose, ATieWithinTheChi2DifferencesOwnNoiseIsReported) {
  Mock sim;
  const scene::Scene s = base();
  const auto real = both_effects_truth(sim, s);
  gap::DiagnoseOptions o = untied_fit_options();
  o.tie_sigmas = 100;  // surely tied: the report then holds the difference and its sd
  const gap::Diagnosis d = gap::diagnose(real, s, o, sim);
  ASSERT_EQ(d.report["confounding"].size(), 1u) << d.report["confounding"].dump();
  const auto& c = d.report["confounding"][0];
  const double dchi2 = c["delta_chi2"].get<double>(), sd = c["delta_chi2_sd"].get<double>();
  double chi2_sum = 0;
  for (const auto& a : d.report["attribution"])
    if (a["effect"] != "none") chi2_sum += a["chi2"].get<double>();
  std::printf("noise-aware tie: delta chi2 %.4g, its sd %.4g\n", dchi2, sd);
  ASSERT_GT(dchi2, 0.0);
  EXPECT_GT(sd, 0.0);
  EXPECT_LT(sd, 2 * std::sqrt(chi2_sum));
  o.tie_sigmas = 0.99 * dchi2 / sd;  // just short
  EXPECT_TRUE(gap::diagnose(real, s, o, sim).confounded_with.empty());
  o.tie_sigmas = 1.01 * dchi2 / sd;  // just beyond
  const gap::Diagnosis d1 = gap::diagnose(real, s, o, sim);
  ASSERT_EQ(d1.confounded_with.size(), 1u);
  EXPECT_EQ(d1.best_effect, d.best_effect);
  EXPECT_EQ(d1.report["confounding_rule"]["or_within_sd_of_the_difference"].get<double>(), o.tie_sigmas);
  EXPECT_NE(d1.markdown.find("sd of the difference's own noise"), std::string::npos);
  EXPECT_NE(d1.markdown.find("(its sd "), std::string::npos) << d1.markdown;
}

// The confirmation rules on data that two effects explain about equally: "first" stops at the
// first confirmed candidate in BIC order; "best" re-simulates every leading candidate and blames
// the confirmed one with the lowest re-simulated misfit.
TEST(Diagnose, ConfirmationBestBlamesTheLowestReSimulatedMisfitAndFirstStopsAtTheFirst) {
  Mock sim;
  const scene::Scene s = base();
  const auto real = both_effects_truth(sim, s);
  gap::DiagnoseOptions o;
  o.effects = two();
  o.grid_points = 4;
  o.confirm_rule = "first";
  const gap::Diagnosis first = gap::diagnose(real, s, o, sim);
  const auto& tf = first.report["confirmation"];
  ASSERT_FALSE(tf.empty());
  EXPECT_TRUE(tf.back()["confirmed"].get<bool>());  // stopped at the first confirmed
  for (size_t q = 0; q + 1 < tf.size(); ++q) EXPECT_FALSE(tf[q]["confirmed"].get<bool>());
  EXPECT_EQ(first.best_effect, tf.back()["effect"]);
  o.confirm_rule = "best";
  const gap::Diagnosis best = gap::diagnose(real, s, o, sim);
  const auto& tb = best.report["confirmation"];
  ASSERT_EQ(tb.size(), 2u);  // both beat the baseline on their fits: both re-simulated
  double lowest = 1e300;
  std::string arg;
  for (const auto& t : tb)
    if (t["confirmed"].get<bool>() && t["chi2_resimulated"].get<double>() < lowest) {
      lowest = t["chi2_resimulated"];
      arg = t["effect"];
    }
  ASSERT_FALSE(arg.empty());
  EXPECT_EQ(best.best_effect, arg);
  // the re-simulated weights: the tried candidates and the baseline sum to 1, the blamed one
  // (lowest re-simulated misfit, one parameter each) weighs most among the candidates; the
  // report shows them, and "best" is the default
  double wsum = best.report["confirmation_baseline"]["weight_resimulated"].get<double>(), wmax = 0;
  std::string wargmax;
  for (const auto& t : tb) {
    const double w = t["weight_resimulated"].get<double>();
    wsum += w;
    if (w > wmax) {
      wmax = w;
      wargmax = t["effect"];
    }
  }
  EXPECT_NEAR(wsum, 1.0, 1e-12);
  EXPECT_EQ(wargmax, arg);
  EXPECT_NE(best.markdown.find("| effect | strength | chi^2 interpolated | chi^2 re-simulated | confirmed | weight |"),
            std::string::npos);
  EXPECT_NE(best.markdown.find("the confirmed one with the lowest re-simulated misfit is blamed"), std::string::npos);
  EXPECT_EQ(gap::DiagnoseOptions{}.confirm_rule, "best");
  o.confirm_rule = "bogus";
  EXPECT_THROW(gap::diagnose(real, s, o, sim), InputError);
}

// Data made with cohesion x 4 at 1.5 D and by `at_withheld` at 2.5 D, diagnosed with cohesion
// alone and 2.5 D withheld: the fit comes from 1.5 D and is judged on the other model's data.
gap::Diagnosis cohesion_fit_judged_at_2_5(Mock& sim, const scene::Scene& at_withheld) {
  const scene::Scene s = base();
  auto real = truth(sim, gap::with_effect(s, *gap::find_effect("cohesion"), 4.0), {1.5});
  const auto held = truth(sim, at_withheld, {2.5});
  real.items.insert(real.items.end(), held.items.begin(), held.items.end());
  gap::DiagnoseOptions o;
  o.effects = gap::parse_effect_list("cohesion");
  o.withhold = "gap_over_D=2.5";
  return gap::diagnose(real, s, o, sim);
}

TEST(Diagnose, WithheldConditionsAreEvaluatedAndOverFittingIsFlagged) {
  Mock sim;
  // the truth differs from every candidate only at the withheld gap: cohesion fits gap 1.5, the
  // gap-2.5 data come from another model (here: rolling), so the fit does not carry over
  const gap::Diagnosis d =
      cohesion_fit_judged_at_2_5(sim, gap::with_effect(base(), *gap::find_effect("rolling_resistance"), 0.3));
  EXPECT_EQ(d.best_effect, "cohesion");
  EXPECT_GT(d.report["n_withheld"].get<int>(), 0);
  EXPECT_TRUE(d.report["shrink"]["over_fitting"].get<bool>());
  EXPECT_TRUE(d.report["shrink"]["withheld"]["gap_beyond_noise"].get<bool>());
}

// Withheld data that agree with the baseline within their noise have no gap to shrink: the
// report says so, and a fit that predicts a change there (cohesion fitted at 1.5 D moves every
// observable at 2.5 D) is over-fitting because it opens a gap, not because a shrink was small.
TEST(Diagnose, WithheldDataWithinTheirNoiseAreSaidToShowNoGapAndAFitThatOpensOneOverFits) {
  Mock sim;
  const gap::Diagnosis d = cohesion_fit_judged_at_2_5(sim, base());
  ASSERT_EQ(d.best_effect, "cohesion");
  const auto& w = d.report["shrink"]["withheld"];
  EXPECT_FALSE(w["gap_beyond_noise"].get<bool>()) << w.dump();
  EXPECT_GT(w["p_before"].get<double>(), 0.05);
  EXPECT_LT(w["p_after"].get<double>(), 0.05);
  EXPECT_TRUE(d.report["shrink"]["over_fitting"].get<bool>());
  EXPECT_NE(d.markdown.find("no gap beyond their noise"), std::string::npos);
  EXPECT_NE(d.markdown.find("opens a gap beyond noise"), std::string::npos);
}

TEST(Diagnose, BadWithholdAndConditionsTheSceneCannotRunAreInputErrors) {
  Mock sim;
  const scene::Scene s = base();
  auto real = truth(sim, s, {2.0});
  gap::DiagnoseOptions o;
  o.effects = two();
  o.withhold = "gap_over_D=9";
  EXPECT_THROW(gap::diagnose(real, s, o, sim), InputError);
  o.withhold = "colour=red";
  EXPECT_THROW(gap::diagnose(real, s, o, sim), InputError);
  o.withhold = "";
  real.items[0].gap_over_D = 80;  // beyond blade.gap_over_D's range
  try {
    gap::diagnose(real, s, o, sim);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot run"), std::string::npos) << e.what();
  }
}

// The mock self-tests' options: seed 11, the two mock effects, `trials` trials.
gap::SelftestOptions mock_selftest_options(int trials) {
  gap::SelftestOptions o;
  o.trials = trials;
  o.seed = 11;
  o.diagnose.effects = two();
  return o;
}

TEST(Selftest, BlindTrialsWithAnAnalyticSimulatorNameTheHiddenEffectAndReuseTheResponses) {
  Mock sim;
  gap::SelftestOptions o = mock_selftest_options(4);
  o.diagnose.grid_points = 3;
  const auto r = gap::selftest(base(), o, sim);
  EXPECT_EQ(r.json["trials"].size(), 4u);
  EXPECT_GE(r.json["named"].get<int>(), 3);
  int total = 0;
  for (auto it = r.json["confusion"].begin(); it != r.json["confusion"].end(); ++it)
    for (auto jt = it.value().begin(); jt != it.value().end(); ++jt) total += jt.value().get<int>();
  EXPECT_EQ(total, 4);
  EXPECT_GT(r.json["median_withheld_shrink"].get<double>(), 0.5);
  // the second median: over the trials whose withheld data showed a gap beyond their noise
  int beyond = 0;
  for (const auto& t : r.json["trials"])
    beyond += t["withheld_shrink"].is_number() && t["withheld_gap_beyond_noise"] == true;
  EXPECT_EQ(r.json["n_withheld_gap_beyond_noise"].get<int>(), beyond);
  if (beyond > 0) {
    EXPECT_TRUE(r.json["median_withheld_shrink_beyond_noise"].is_number());
  }
  for (const auto& t : r.json["trials"]) {
    EXPECT_TRUE(t.contains("hidden_effect"));
    EXPECT_TRUE(t.contains("hidden_strength"));
    EXPECT_TRUE(t.contains("withheld_shrink"));
    EXPECT_TRUE(t.contains("withheld_gap_beyond_noise"));
    // how visible the hidden effect was: the baseline's calibration misfit over its points
    EXPECT_GT(t.value("baseline_chi2_calibration", -1.0), 0.0);
    EXPECT_GT(t.value("n_calibration", 0), 0);
    EXPECT_TRUE(t.contains("detectable"));
  }
  EXPECT_NE(r.markdown.find("| baseline chi2 / n |"), std::string::npos);
  EXPECT_NE(r.markdown.find("| detectable |"), std::string::npos);
  EXPECT_GE(r.json["n_detectable"].get<int>(), 3);  // the mock's effects are strong: most trials are visible
  EXPECT_LE(r.json["named_detectable"].get<int>(), r.json["n_detectable"].get<int>());
  EXPECT_LE(r.json["named_detectable"].get<int>(), r.json["named"].get<int>());
}

// --observables: the synthetic data hold only the observables named (a rig that measures
// fewer), so each trial is calibrated on those alone; an unknown name is refused up front.
TEST(Selftest, SyntheticDataHoldOnlyTheObservablesNamed) {
  Mock sim;
  gap::SelftestOptions o = mock_selftest_options(2);
  o.observables = {"coverage", "jam_frequency_hz"};
  const auto r = gap::selftest(base(), o, sim);
  for (const auto& t : r.json["trials"]) EXPECT_EQ(t.value("n_calibration", 0), 2 * 2) << t.dump();  // 2 observables x 2 gaps
  o.observables = {"coverage", "heap_volume"};
  const int before = sim.runs_done();
  try {
    gap::selftest(base(), o, sim);
    FAIL() << "no error for an unknown observable";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown observable 'heap_volume'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(sim.runs_done(), before);
}

// --withheld-truth-replicates: the hidden truth gets its own number of seeds at the withheld
// (last) gap, the calibration gaps keep truth_replicates; the first seeds are the same runs.
TEST(Selftest, TheWithheldGapsTruthCanHaveMoreSeedsThanTheCalibrationGaps) {
  struct Recording : Mock {
    std::map<double, std::set<long long>> truth_seeds;  // gap -> seeds of the hidden-truth runs
    std::vector<gap::RunObservables> run(const std::vector<scene::Scene>& scenes, const std::string& what) override {
      if (what.find("hidden truth") != std::string::npos)
        for (const auto& s : scenes) truth_seeds[s.num("blade.gap_over_D")].insert(s.integer("run.seed"));
      return Mock::run(scenes, what);
    }
  };
  Recording sim;
  gap::SelftestOptions o = mock_selftest_options(1);
  o.gaps = {1.5, 2.5, 2.0};
  o.truth_replicates = 2;
  o.withheld_truth_replicates = 4;
  gap::selftest(base(), o, sim);
  EXPECT_EQ(sim.truth_seeds[1.5], (std::set<long long>{100000, 100001}));
  EXPECT_EQ(sim.truth_seeds[2.5], (std::set<long long>{100000, 100001}));
  EXPECT_EQ(sim.truth_seeds[2.0], (std::set<long long>{100000, 100001, 100002, 100003}));
}

TEST(Selftest, TheFastTiersRigLeavesOutTheHeapAngleAndTheVelocitiesBehindTheBlade) {
  const auto fast = gap::default_selftest_observables("fast");
  EXPECT_TRUE(gap::default_selftest_observables("paper").empty());  // paper: every observable
  EXPECT_EQ(fast.size() + 2, gap::observables().size());
  for (const auto& name : fast) {
    EXPECT_NE(gap::find_observable(name), nullptr) << name;
    EXPECT_NE(name, "heap_angle_deg");
    EXPECT_NE(name, "ux_under_blade");
  }
  Mock sim;
  gap::SelftestOptions o = mock_selftest_options(1);
  o.observables = fast;
  const auto r = gap::selftest(base(), o, sim);
  EXPECT_EQ(r.json["observables"].get<std::vector<std::string>>(), fast);  // the rig is on record
  EXPECT_NE(r.markdown.find("The synthetic data hold only: deposited_volume_per_area"), std::string::npos) << r.markdown;
}

// An engine whose cohesion response holds only at the simulated grid strengths: a fit between
// them is a promise the re-simulation breaks, and the confirmation must refuse to blame it.
class GridOnlyCohesion : public Mock {
 public:
  std::vector<gap::RunObservables> run(const std::vector<scene::Scene>& scenes, const std::string& what) override {
    std::vector<scene::Scene> v = scenes;
    for (auto& s : v) {
      const double c = s.num("material.cohesion_multiplier");
      if (std::abs(c - 0.5) > 1e-9 && std::abs(c - 1.0) > 1e-9 && std::abs(c - 8.0) > 1e-9)
        s.set_value("material.cohesion_multiplier", 1.0, "test");
    }
    return Mock::run(v, what);
  }
};

TEST(Diagnose, AnEffectWhoseFitIsNotReproducedByReSimulationIsNotBlamed) {
  const scene::Scene s = base();
  Mock truth_sim;
  const auto real = truth(truth_sim, gap::with_effect(s, *gap::find_effect("cohesion"), 3.0), {1.5, 2.5});
  gap::DiagnoseOptions o;
  o.effects = gap::parse_effect_list("cohesion");
  o.baseline_replicates = 3;
  o.withhold = "none";
  GridOnlyCohesion flaky;
  const gap::Diagnosis d = gap::diagnose(real, s, o, flaky);
  EXPECT_EQ(d.best_effect, "none");
  ASSERT_EQ(d.report["confirmation"].size(), 1u);
  EXPECT_EQ(d.report["confirmation"][0]["effect"], "cohesion");
  EXPECT_FALSE(d.report["confirmation"][0]["confirmed"].get<bool>());
  // the same data with an engine that does reproduce it: confirmed and blamed
  Mock good;
  const gap::Diagnosis d2 = gap::diagnose(real, s, o, good);
  EXPECT_EQ(d2.best_effect, "cohesion");
  ASSERT_GE(d2.report["confirmation"].size(), 1u);
  EXPECT_TRUE(d2.report["confirmation"].back()["confirmed"].get<bool>());
}
