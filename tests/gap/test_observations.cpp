// The observations file: validation errors name the file and the entry (exit 2 at the CLI),
// unknown observables list the known ones; round trip; means and spreads over replicates.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "engine/analysis/csv.h"
#include "engine/gap/observations.h"
#include "engine/util/atomic_file.h"
#include "engine/util/errors.h"

using namespace spreadlab;
using nlohmann::json;

namespace {
std::string error_of(const json& j) {
  try {
    gap::parse_observations(j, "obs.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
json one(json e) {
  json good = {{"observable", "coverage"}, {"gap_over_D", 1.5}, {"speed", 0.08}, {"value", 0.9}, {"sigma", 0.01}};
  return {{"observations", {good, e}}};
}
}  // namespace

TEST(Observations, UnknownObservableIsAnErrorNamingFileEntryAndTheKnownNames) {
  const std::string m = error_of(one({{"observable", "jam_rate"}, {"gap_over_D", 1.5}, {"speed", 0.08}, {"value", 1}, {"sigma", 1}}));
  EXPECT_NE(m.find("obs.json"), std::string::npos) << m;
  EXPECT_NE(m.find("observations[1]"), std::string::npos) << m;
  EXPECT_NE(m.find("jam_rate"), std::string::npos) << m;
  EXPECT_NE(m.find("jam_frequency_hz"), std::string::npos) << m;  // the known list
  EXPECT_NE(m.find("deposited_volume_per_area"), std::string::npos) << m;
}

TEST(Observations, MissingZeroOrNegativeSigmaAndMissingConditionsAreErrors) {
  json e = {{"observable", "jam_frequency_hz"}, {"gap_over_D", 1.5}, {"speed", 0.08}, {"value", 60.0}};
  EXPECT_NE(error_of(one(e)).find("missing \"sigma\""), std::string::npos);
  e["sigma"] = -1.0;
  EXPECT_NE(error_of(one(e)).find("negative"), std::string::npos);
  e["sigma"] = 0.0;
  EXPECT_NE(error_of(one(e)).find("sigma"), std::string::npos);
  e["sigma"] = "big";
  EXPECT_NE(error_of(one(e)).find("not a finite number"), std::string::npos);
  e["sigma"] = 4.0;
  e.erase("gap_over_D");
  EXPECT_NE(error_of(one(e)).find("gap_over_D"), std::string::npos);
  json p = {{"observable", "ux_before_blade"}, {"gap_over_D", 1.5}, {"speed", 0.08}, {"value", 0.5}, {"sigma", 0.05}};
  EXPECT_NE(error_of(one(p)).find("at_over_D"), std::string::npos);
  EXPECT_NE(error_of(json{{"observations", json::array()}}).find("empty"), std::string::npos);
  EXPECT_NE(error_of(json::array()).find("obs.json"), std::string::npos);
  // duplicates of a point
  json d = {{"observable", "coverage"}, {"gap_over_D", 1.5}, {"speed", 0.08}, {"value", 0.8}, {"sigma", 0.01}};
  EXPECT_NE(error_of(one(d)).find("duplicate"), std::string::npos);
}

// Regression (fuzz_observations, UBSan): "n" beyond int's range was cast to int undefinedly.
TEST(Observations, ReplicateCountMustBeAWholeNumberInRangeAndSpreadNonNegative) {
  json e = {{"observable", "layer_solid_fraction"}, {"gap_over_D", 1.5}, {"speed", 0.08}, {"value", 0.8}, {"sigma", 0.01}};
  for (double bad : {3.21475e10, -2.0, 0.0, 2.5, 1e300}) {
    e["n"] = bad;
    EXPECT_NE(error_of(one(e)).find("\"n\" (replicates) must be a whole number"), std::string::npos) << bad;
  }
  e["n"] = 3;
  e["spread"] = -0.1;
  EXPECT_NE(error_of(one(e)).find("\"spread\""), std::string::npos);
  e["spread"] = 0.02;
  EXPECT_EQ(error_of(one(e)), "");
}

TEST(Observations, WriteThenReadGivesTheSamePointsAndBadJsonNamesTheFile) {
  const std::string dir = ::testing::TempDir() + "/gap_obs";
  std::filesystem::create_directories(dir);
  gap::Observations o;
  o.description = "rig A";
  gap::Observation a;
  a.observable = "ux_before_blade";
  a.gap_over_D = 2.0;
  a.speed = 0.08;
  a.at_over_D = 1.5;
  a.value = 0.55;
  a.sigma = 0.05;
  o.items.push_back(a);
  gap::write_observations(dir + "/o.json", o);
  const auto b = gap::read_observations(dir + "/o.json");
  ASSERT_EQ(b.items.size(), 1u);
  EXPECT_EQ(b.items[0].key(), a.key());
  EXPECT_EQ(b.description, "rig A");
  write_file_atomic(dir + "/bad.json", "{ nope");
  try {
    gap::read_observations(dir + "/bad.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos);
  }
  EXPECT_THROW(gap::read_observations(dir + "/missing.json"), InputError);
}

TEST(Observations, CombineRunsGivesMeanAndStandardErrorPerConditionAndObservable) {
  std::vector<gap::RunObservables> runs(4);
  const double vals[4] = {100, 110, 90, 300};
  for (int k = 0; k < 4; ++k) {
    runs[k].gap_over_D = k < 3 ? 1.5 : 2.5;
    runs[k].speed = 0.08;
    runs[k].scalar["jam_frequency_hz"] = vals[k];
    runs[k].profile["ux_under_blade"][1.0] = 0.1 * k;
  }
  const auto o = gap::combine_runs(runs);
  bool found = false;
  for (const auto& ob : o.items)
    if (ob.observable == "jam_frequency_hz" && ob.gap_over_D == 1.5) {
      found = true;
      EXPECT_DOUBLE_EQ(ob.value, 100.0);
      EXPECT_EQ(ob.n, 3);
      EXPECT_NEAR(ob.spread, 10.0, 1e-12);
      EXPECT_NEAR(ob.sigma, 10.0 / std::sqrt(3.0), 1e-9);
    }
  EXPECT_TRUE(found);
  EXPECT_EQ(o.items.size(), 4u);  // 2 observables x 2 conditions
  // the combined file is valid input
  EXPECT_NO_THROW(gap::parse_observations(gap::to_json(o), "combined"));
}

namespace {
// One analysed run per (gap, mass flow) pair, at 0.08 m/s over a 1 s window.
std::vector<gap::RunObservables> mass_flow_runs(const std::vector<std::pair<double, double>>& gap_and_value) {
  std::vector<gap::RunObservables> runs;
  for (const auto& [gap, value] : gap_and_value) {
    gap::RunObservables r;
    r.gap_over_D = gap;
    r.speed = 0.08;
    r.window_s = 1.0;
    r.scalar["mass_flow_rate"] = value;
    runs.push_back(r);
  }
  return runs;
}
}  // namespace

TEST(Observations, PooledSpreadIsTheRmsOfTheConditionsSpreadsPerObservable) {
  // two seeds at each of two gaps: sds 10 (1.5 D) and 0 (2.5 D, the repeats happened to agree)
  const auto runs = mass_flow_runs({{1.5, 100 - 10 / std::sqrt(2.0)}, {1.5, 100 + 10 / std::sqrt(2.0)}, {2.5, 50}, {2.5, 50}});
  const auto own = gap::combine_runs(runs, 0.0, false), pooled = gap::combine_runs(runs, 0.0, true);
  ASSERT_EQ(own.items.size(), 2u);
  ASSERT_EQ(pooled.items.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const bool narrow = own.items[i].gap_over_D == 1.5;
    EXPECT_NEAR(own.items[i].spread, narrow ? 10.0 : 0.0, 1e-9);
    EXPECT_NEAR(pooled.items[i].spread, std::sqrt(50.0), 1e-9);  // sqrt((10^2 + 0^2) / 2)
    EXPECT_NEAR(pooled.items[i].sigma, std::sqrt(50.0) / std::sqrt(2.0), 1e-9);
    EXPECT_DOUBLE_EQ(pooled.items[i].value, own.items[i].value);
  }
}

// sigma_dof: the degrees of freedom of the spread a sigma came from (n - 1, or the pool's sum
// over the conditions), 0 where a floor set sigma; written, read back, and never negative.
TEST(Observations, ASigmaCarriesTheDegreesOfFreedomOfTheSpreadItCameFrom) {
  // 3 seeds at 1.5 D (sd 10), 2 agreeing at 2.5 D
  const auto runs = mass_flow_runs({{1.5, 90}, {1.5, 100}, {1.5, 110}, {2.5, 50}, {2.5, 50}});
  const auto own = gap::combine_runs(runs, 0.0, false), pooled = gap::combine_runs(runs, 0.0, true);
  ASSERT_EQ(own.items.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const bool narrow = own.items[i].gap_over_D == 1.5;
    // 2.5 D: the repeats' sd is 0, so the observable's floor sets sigma: exact
    EXPECT_EQ(own.items[i].sigma_dof, narrow ? 2.0 : 0.0);
    EXPECT_EQ(pooled.items[i].sigma_dof, 3.0);  // (3 - 1) + (2 - 1)
  }
  const auto back = gap::parse_observations(gap::to_json(pooled), "pooled");
  for (size_t i = 0; i < 2; ++i) EXPECT_EQ(back.items[i].sigma_dof, 3.0);
  nlohmann::json j = gap::to_json(pooled);
  j["observations"][1]["sigma_dof"] = -1;
  try {
    gap::parse_observations(j, "obs.json");
    FAIL() << "a negative sigma_dof was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("obs.json: observations[1] (mass_flow_rate): \"sigma_dof\""), std::string::npos)
        << e.what();
  }
}

// The layer's mean height (A9, session 17): taken from the analysis, and a run analysed before
// the key existed is analysed again from its files, the other observables unchanged.
TEST(Observations, TheLayersMeanHeightComesFromA9AndAnOlderAnalysisIsRedone) {
  namespace fs = std::filesystem;
  const std::string dir = (fs::temp_directory_path() / "spreadlab_test_mean_height_run").string();
  fs::remove_all(dir);
  fs::create_directories(dir + "/analysis");
  const double D = 4.5e-5;
  const json summary = {{"D", D}, {"gap_over_D", 2.0}, {"speed", 0.08}, {"width_over_D", 5.0},
                        {"analysis_window", {{"x_from_over_D", 0.0}, {"x_to_over_D", 8.0}, {"t_start", 0.0}, {"t_end", 0.0045}}}};
  write_file_atomic(dir + "/summary.json", summary.dump());
  // three clumps in the window (heights 0.4, 0.5, 0.9 D), one beyond it
  std::string csv = "x,y,z,volume\n";
  const double xs[4] = {1, 3, 5, 12}, zs[4] = {0.4, 0.5, 0.9, 3.0};
  for (int i = 0; i < 4; ++i) {
    char b[160];
    std::snprintf(b, sizeof b, "%.9g,%.9g,%.9g,%.9g\n", xs[i] * D, 1.0 * D, zs[i] * D, 3e-14);
    csv += b;
  }
  write_file_atomic(dir + "/layer.csv", csv);
  const gap::RunObservables fresh = gap::observe_run_dir(dir);
  ASSERT_TRUE(fresh.scalar.count("layer_mean_height_over_D"));
  EXPECT_NEAR(fresh.scalar.at("layer_mean_height_over_D"), (0.4 + 0.5 + 0.9) / 3, 1e-9);
  // an older analysis: A9 without the key
  json a = json::parse(analysis::read_text_file(dir + "/analysis/summary.json"));
  a["A9_layer_quality"].erase("mean_height_over_D");
  write_file_atomic(dir + "/analysis/summary.json", a.dump());
  EXPECT_FALSE(gap::extract_observables(summary, a, 0.0, "old").scalar.count("layer_mean_height_over_D"));
  const gap::RunObservables redone = gap::observe_run_dir(dir);
  ASSERT_TRUE(redone.scalar.count("layer_mean_height_over_D"));
  EXPECT_EQ(redone.scalar.at("layer_mean_height_over_D"), fresh.scalar.at("layer_mean_height_over_D"));
  EXPECT_EQ(redone.scalar, fresh.scalar);
  EXPECT_TRUE(json::parse(analysis::read_text_file(dir + "/analysis/summary.json"))["A9_layer_quality"].contains("mean_height_over_D"));
  fs::remove_all(dir);
}
