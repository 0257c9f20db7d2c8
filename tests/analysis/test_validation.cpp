// spreadlab validate: every verdict rule on synthetic run summaries with known answers (agree and
// disagree), seeds giving a spread, missing gaps giving "not measured", and bad input.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>

#include "engine/analysis/validation.h"
#include "engine/util/errors.h"

using namespace spreadlab::analysis;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// The structure and reference values of shared/reference/paper-findings.json (copied so that the
// test does not depend on the shared folder).
json paper_findings() {
  return json::parse(R"({
  "source": "test copy of the paper's findings",
  "conditions": {"D_m": 4.5e-5, "U_m_per_s": 0.08, "t0_s": 5.625e-4, "gaps_over_D": [1.5, 2.0, 2.5, 3.0],
                 "domain_over_D": [400, 10], "clumps": 16000, "layer_over_D": 300, "analysed_over_D": 200},
  "findings": [
    {"id": 1, "analysis": "A1", "text": "u_x/U at H = delta is about 0.86 for every gap", "value": 0.86},
    {"id": 2, "analysis": "A1", "text": "u_x/U plateaus above H1 = delta + D"},
    {"id": 3, "analysis": "A1", "text": "delta = 3.0 D: u_x/U(0.5 D) about 0.1; band about 4 D", "value": 0.1, "band_over_D": 4.0},
    {"id": 4, "analysis": "A1", "text": "gradient about 0.4 U/D for delta < 2.5 D", "value_U_per_D": 0.4},
    {"id": 5, "analysis": "A2", "text": "under the blade", "max_at_l_over_D": 2.0, "gradient_U_per_D": 0.1},
    {"id": 6, "analysis": "A3", "text": "deposit linear in the gap"},
    {"id": 7, "analysis": "A3", "text": "delta_c = 1.0 D", "delta_c_over_D": 1.0},
    {"id": 8, "analysis": "A4", "text": "patch count falls sharply with the gap"},
    {"id": 9, "analysis": "A5", "text": "1.5 D: longest 13 D, mean 4-5 D", "longest_over_D": 13.0, "mean_over_D": [4.0, 5.0]},
    {"id": 10, "analysis": "A5", "text": "2.0 D: longest 4-5 D", "longest_over_D": [4.0, 5.0]},
    {"id": 11, "analysis": "A5", "text": "patch frequency falls with length"},
    {"id": 12, "analysis": "A6", "text": "1.5 D: exponential; longest 0.56 t0 at 9 Hz", "longest_over_t0": 0.56, "longest_hz": 9.0},
    {"id": 13, "analysis": "A6", "text": "longest jam and short-jam frequency fall with the gap"},
    {"id": 14, "analysis": "A7", "text": "many bursts at 1.5 D, fewer with the gap"},
    {"id": 15, "analysis": "A8", "text": "heap enriched in large; layer at 1.5 D lacks them"}
  ]})");
}

const std::vector<double> kGaps = {1.5, 2.0, 2.5, 3.0};

ValidationRun run(json analysis, double seed = 1) {
  ValidationRun r;
  r.dir = "run-g" + analysis["gap_over_D"].dump() + "-s" + json(seed).dump();
  r.analysis_name = r.dir + "/analysis/summary.json";
  r.analysis = std::move(analysis);
  r.run = {{"seed", seed}, {"clumps", 1500}, {"commit", "abc1234"}};
  return r;
}

json summary(double gap) { return {{"gap_over_D", gap}}; }

json profile(const std::vector<double>& pos, const std::vector<double>& ux) {
  return {{"coordinate", "x"}, {"pos_over_D", pos}, {"ux_over_U", ux}, {"samples", std::vector<double>(pos.size(), 100.0)}};
}

// A1 profile: u = slope * H up to H1 = gap + D, then flat (or rising on at `above` U/D).
json before_blade(double gap, double slope, double above, double at_gap = 0.86) {
  std::vector<double> h, u;
  const double h1 = gap + 1.0;
  for (int i = 1; i <= 11; ++i) {
    const double H = 0.5 * i;
    h.push_back(H);
    u.push_back(H <= h1 ? slope * H : slope * h1 + above * (H - h1));
  }
  return {{"ux_over_U_at_H_eq_gap", at_gap}, {"ux_over_U_at_H_0p5D", u[0]}, {"plateau_ux_over_U", slope * h1},
          {"band_gradient_U_per_D", slope}, {"profile", profile(h, u)}};
}

// A2 profile of the paper's shape: dragged under the blade, a jump across the tip, a maximum
// at l = 3 D, then down to a plateau (paper_like = false: none of that).
json under_blade(bool paper_like) {
  std::vector<double> l, u;
  for (int i = 0; i < 20; ++i) {
    const double x = -19 + 2 * i;
    l.push_back(x);
    double v = 0.01 * (x + 19) - 0.2;  // pushed back under the blade, rising steadily, no maximum
    if (paper_like) v = x < -3 ? 0.05 : x < -2 ? 0.1 : x < 0 ? 0.2 : x < 2 ? 0.45 : x < 4 ? 0.5 : x < 6 ? 0.4 : x < 8 ? 0.3 : 0.2;
    u.push_back(v);
  }
  return {{"l_over_D_at_max", paper_like ? 3.0 : 19.0}, {"ux_over_U_max", paper_like ? 0.5 : 0.18},
          {"gradient_at_l_1D_U_per_D", paper_like ? 0.1 : 0.0}, {"profile", profile(l, u)}};
}

// A4/A5 of a 200 D window with these patch lengths over a spreading time t.
json patches(const std::vector<double>& lengths, double t = 0.1) {
  json ps = json::array(), freq = json::object();
  double longest = 0, sum = 0;
  std::map<double, int> n;
  for (size_t i = 0; i < lengths.size(); ++i) {
    ps.push_back({{"length_over_D", lengths[i]}, {"x_start_over_D", 10.0 * i}, {"legends", lengths[i] - 1}});
    longest = std::max(longest, lengths[i]);
    sum += lengths[i];
    ++n[lengths[i]];
  }
  for (const auto& [len, k] : n) freq[json(len).dump()] = k / t;
  return {{"n_patches", lengths.size()}, {"longest_over_D", longest}, {"mean_length_over_D", lengths.empty() ? 0 : sum / lengths.size()},
          {"patches", ps}, {"frequency_hz_by_length", freq}, {"window", {{"x_from_over_D", 0.0}, {"x_to_over_D", 200.0}}},
          {"width_over_D", 10.0}, {"D", 4.5e-5}};
}

json jams(double longest, double short_hz, bool fit = true) {
  json h = json::array();
  for (int i = 0; i < 20; ++i) h.push_back({{"lo_over_t0", 0.05 * i}, {"hi_over_t0", 0.05 * (i + 1)}, {"hz", short_hz * std::exp(-i)}});
  return {{"max_duration_over_t0", longest}, {"n_jams", 100}, {"frequency_hz_by_duration", h},
          {"exp_fit", fit ? json{{"A_hz", short_hz}, {"tau_over_t0", 0.05}, {"bins_fitted", 8}} : json(nullptr)}};
}

json segregation(double heap_ratio, double layer_ratio) {
  return {{"heap_initial", {{"classes", {{"0", {{"n", 100}, {"volume_m3", 1e-12}}}, {"1", {{"n", 10}, {"volume_m3", 2e-12}}}}}}},
          {"volume_fraction_ratio_heap_over_heap_initial", {{"0", 0.9}, {"1", heap_ratio}}},
          {"volume_fraction_ratio_layer_over_heap_initial", {{"0", 1.1}, {"1", layer_ratio}}}};
}

// A run at each gap whose every analysis matches the paper.
std::vector<ValidationRun> paper_like_runs() {
  std::vector<ValidationRun> runs;
  const std::map<double, std::vector<double>> lengths = {
      {1.5, {2, 2, 2, 2, 2, 3, 3, 3, 4, 5, 6, 8, 13}}, {2.0, {2, 2, 2, 2, 3, 5}}, {2.5, {2, 2, 3}}, {3.0, {2}}};
  for (double g : kGaps) {
    json s = summary(g);
    s["A1_before_blade"] = before_blade(g, 0.4, 0.0);
    if (g == 3.0) s["A1_before_blade"] = before_blade(g, 0.3, 0.0), s["A1_before_blade"]["ux_over_U_at_H_0p5D"] = 0.1;
    s["A2_under_blade"] = under_blade(true);
    s["A3_deposit"] = {{"deposited_volume_m3", 2e-11 * (g - 1.0)}};
    s["A4_A5_A9_patches"] = patches(lengths.at(g));
    s["A6_jams"] = jams(0.56 / g * 1.5, 1000 / g);
    s["A7_bursts"] = {{"n_peaks", static_cast<int>(12 / g)}, {"rate_hz", 100 / g}};
    s["A8_segregation"] = segregation(g < 2.5 ? 1.2 : 1.0, g == 1.5 ? 0.5 : 1.0);
    runs.push_back(run(s));
  }
  return runs;
}

const FindingResult& finding(const ValidationResult& r, int id) {
  for (const auto& f : r.findings)
    if (f.id == id) return f;
  throw std::runtime_error("no finding " + std::to_string(id));
}

Verdict verdict(const std::vector<ValidationRun>& runs, int id) {
  static ValidationResult keep;
  keep = validate_runs(runs, paper_findings(), "findings.json");
  return finding(keep, id).verdict;
}

std::string input_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const spreadlab::InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

}  // namespace

TEST(Validation, StatOverSeeds) {
  const Stat s = stat_of({1.0, 2.0, 3.0});
  EXPECT_EQ(s.n, 3);
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.sd, 1.0);
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 3.0);
  EXPECT_DOUBLE_EQ(stat_of({5.0}).sd, 0.0);
}

TEST(Validation, CombineRule) {
  using C = CheckStatus;
  EXPECT_EQ(combine({C::pass, C::pass}), Verdict::agree);
  EXPECT_EQ(combine({C::pass, C::not_measured}), Verdict::partly);
  EXPECT_EQ(combine({C::pass, C::fail}), Verdict::partly);
  EXPECT_EQ(combine({C::partial, C::fail}), Verdict::partly);
  EXPECT_EQ(combine({C::fail, C::not_measured}), Verdict::disagree);
  EXPECT_EQ(combine({C::not_measured, C::not_measured}), Verdict::not_measured);
  EXPECT_EQ(combine({}), Verdict::not_measured);
}

TEST(Validation, PaperLikeRunsAgreeWithEveryFinding) {
  const auto r = validate_runs(paper_like_runs(), paper_findings(), "findings.json");
  ASSERT_EQ(r.findings.size(), 15u);
  for (const auto& f : r.findings) {
    std::string why;
    for (const auto& k : f.checks) why += std::string(to_string(k.status)) + ": " + k.what + " — " + k.detail + "\n";
    EXPECT_EQ(f.verdict, Verdict::agree) << "F" << f.id << "\n" << why;
  }
  ASSERT_TRUE(r.deposit_fit);
  EXPECT_NEAR(r.deposit_fit->delta_c_over_D, 1.0, 1e-9);
}

TEST(Validation, SeedsGiveSpreadAndVerdictOnTheMean) {
  std::vector<ValidationRun> runs;
  for (auto [seed, u] : {std::pair{1.0, 0.80}, std::pair{2.0, 0.90}, std::pair{3.0, 1.10}}) {
    json s = summary(1.5);
    s["A1_before_blade"] = before_blade(1.5, 0.4, 0.0, u);
    runs.push_back(run(s, seed));
  }
  const auto r = validate_runs(runs, paper_findings(), "findings.json");
  const FindingResult& f = finding(r, 1);
  const GapValues* g = f.quantities.at(0).at(1.5);
  ASSERT_TRUE(g);
  EXPECT_EQ(g->stat.n, 3);
  EXPECT_NEAR(g->stat.mean, 0.9333333, 1e-6);
  const double m = 2.8 / 3;
  EXPECT_NEAR(g->stat.sd, std::sqrt(((0.8 - m) * (0.8 - m) + (0.9 - m) * (0.9 - m) + (1.1 - m) * (1.1 - m)) / 2), 1e-12);
  EXPECT_DOUBLE_EQ(g->stat.min, 0.8);
  EXPECT_DOUBLE_EQ(g->stat.max, 1.1);
  EXPECT_EQ(g->runs.size(), 3u);
  // mean 0.933 is within 0.1 of 0.86 at 1.5 D; the other paper gaps were not run.
  EXPECT_EQ(f.checks.front().status, CheckStatus::pass);
  EXPECT_EQ(f.verdict, Verdict::partly);
  EXPECT_EQ(r.runs.size(), 3u);
  EXPECT_EQ(r.runs[0]["seed"], 1.0);
  EXPECT_EQ(r.runs[0]["commit"], "abc1234");
}

TEST(Validation, F1UxAtGap) {
  auto runs = paper_like_runs();
  for (auto& r : runs) r.analysis["A1_before_blade"]["ux_over_U_at_H_eq_gap"] = 0.5;
  EXPECT_EQ(verdict(runs, 1), Verdict::disagree);
  runs[0].analysis["A1_before_blade"]["ux_over_U_at_H_eq_gap"] = 0.9;
  EXPECT_EQ(verdict(runs, 1), Verdict::partly);
}

TEST(Validation, F2Plateau) {
  auto runs = paper_like_runs();
  for (auto& r : runs) {
    const double g = r.analysis["gap_over_D"];
    r.analysis["A1_before_blade"] = before_blade(g, 0.2, 0.2);  // still rising above H1
  }
  EXPECT_EQ(verdict(runs, 2), Verdict::disagree);
}

TEST(Validation, F3LowerBandAtThreeD) {
  auto runs = paper_like_runs();
  runs[3].analysis["A1_before_blade"]["ux_over_U_at_H_0p5D"] = 0.5;
  EXPECT_EQ(verdict(runs, 3), Verdict::partly);  // band width still about 4 D
  std::vector<double> h, u;
  for (int i = 1; i <= 11; ++i) h.push_back(0.5 * i), u.push_back(i == 1 ? 0.5 : 1.0);  // at the plateau by H = 1 D
  runs[3].analysis["A1_before_blade"] = {{"ux_over_U_at_H_0p5D", 0.5}, {"plateau_ux_over_U", 1.0}, {"profile", profile(h, u)}};
  EXPECT_EQ(verdict(runs, 3), Verdict::disagree);
  runs.pop_back();  // no run at 3 D
  EXPECT_EQ(verdict(runs, 3), Verdict::not_measured);
}

TEST(Validation, F4BandGradientBelow2p5D) {
  auto runs = paper_like_runs();
  for (auto& r : runs) r.analysis["A1_before_blade"]["band_gradient_U_per_D"] = 0.8;
  EXPECT_EQ(verdict(runs, 4), Verdict::disagree);
  runs[3].analysis["A1_before_blade"]["band_gradient_U_per_D"] = 0.4;  // 3 D is not judged
  EXPECT_EQ(verdict(runs, 4), Verdict::disagree);
  runs[0].analysis["A1_before_blade"]["band_gradient_U_per_D"] = 0.45;
  EXPECT_EQ(verdict(runs, 4), Verdict::partly);
}

TEST(Validation, F5UnderBlade) {
  auto runs = paper_like_runs();
  for (auto& r : runs) r.analysis["A2_under_blade"] = under_blade(false);
  EXPECT_EQ(verdict(runs, 5), Verdict::disagree);
}

TEST(Validation, F6F7DepositFit) {
  auto runs = paper_like_runs();
  for (auto& r : runs) {
    const double g = r.analysis["gap_over_D"];
    r.analysis["A3_deposit"]["deposited_volume_m3"] = 1e-11 * (g - 2.0);  // linear, delta_c = 2 D
  }
  EXPECT_EQ(verdict(runs, 6), Verdict::agree);
  EXPECT_EQ(verdict(runs, 7), Verdict::disagree);
  for (auto& r : runs) {
    const double g = r.analysis["gap_over_D"];
    r.analysis["A3_deposit"]["deposited_volume_m3"] = g == 1.5 || g == 3.0 ? 1e-11 : 3e-11;  // not a line
  }
  EXPECT_EQ(verdict(runs, 6), Verdict::disagree);
  runs.resize(2);  // two gaps: a line through them, but no test of linearity
  runs[0].analysis["A3_deposit"]["deposited_volume_m3"] = 1e-11;
  runs[1].analysis["A3_deposit"]["deposited_volume_m3"] = 2e-11;
  EXPECT_EQ(verdict(runs, 6), Verdict::not_measured);
  EXPECT_EQ(verdict(runs, 7), Verdict::agree);  // V = 2e-11 (delta/D - 1)
}

TEST(Validation, DepositsOverDifferentAreasAreScaled) {
  auto runs = paper_like_runs();
  runs[0].analysis["A4_A5_A9_patches"]["window"]["x_to_over_D"] = 100.0;  // half the area of the others
  runs[0].analysis["A3_deposit"]["deposited_volume_m3"] = 0.5e-11;       // so half of 2e-11 (1.5 - 1)
  const auto r = validate_runs(runs, paper_findings(), "findings.json");
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("analysed areas differ"), std::string::npos);
  EXPECT_DOUBLE_EQ(r.deposit.at(1.5)->stat.mean, 1e-11);
  ASSERT_TRUE(r.deposit_fit);
  EXPECT_NEAR(r.deposit_fit->delta_c_over_D, 1.0, 1e-9);
}

TEST(Validation, F8PatchCount) {
  auto runs = paper_like_runs();
  runs[3].analysis["A4_A5_A9_patches"] = patches({2, 4});  // a 4 D patch at 3 D
  EXPECT_EQ(verdict(runs, 8), Verdict::partly);
  for (auto& r : runs) {
    const double g = r.analysis["gap_over_D"];
    r.analysis["A4_A5_A9_patches"] = patches(std::vector<double>(static_cast<size_t>(2 * g), 5.0));  // more with the gap
  }
  EXPECT_EQ(verdict(runs, 8), Verdict::disagree);
}

TEST(Validation, F9F10PatchLengths) {
  auto runs = paper_like_runs();
  runs[0].analysis["A4_A5_A9_patches"] = patches({2, 2, 3});
  runs[1].analysis["A4_A5_A9_patches"] = patches({2, 2, 12});
  EXPECT_EQ(verdict(runs, 9), Verdict::disagree);
  EXPECT_EQ(verdict(runs, 10), Verdict::disagree);
  runs.erase(runs.begin(), runs.begin() + 2);  // no 1.5 or 2.0 D
  EXPECT_EQ(verdict(runs, 9), Verdict::not_measured);
  EXPECT_EQ(verdict(runs, 10), Verdict::not_measured);
}

TEST(Validation, F11FrequencyByLength) {
  auto runs = paper_like_runs();
  for (auto& r : runs) r.analysis["A4_A5_A9_patches"] = patches({2, 6, 6, 6, 8, 8});
  EXPECT_EQ(verdict(runs, 11), Verdict::disagree);  // long patches most frequent, mean constant
}

TEST(Validation, F12Jams) {
  auto runs = paper_like_runs();
  runs[0].analysis["A6_jams"] = jams(1.5, 100, false);
  EXPECT_EQ(verdict(runs, 12), Verdict::disagree);
  runs[0].analysis["A6_jams"] = jams(0.5, 100, false);
  EXPECT_EQ(verdict(runs, 12), Verdict::partly);
}

TEST(Validation, F13JamTrends) {
  auto runs = paper_like_runs();
  for (auto& r : runs) {
    const double g = r.analysis["gap_over_D"];
    r.analysis["A6_jams"] = jams(0.2 * g, 100 * g);  // both rise with the gap
  }
  EXPECT_EQ(verdict(runs, 13), Verdict::partly);  // short jams still at 3 D
  runs[3].analysis["A6_jams"] = jams(0.1, 0.0);
  EXPECT_EQ(verdict(runs, 13), Verdict::partly);  // both fall at 3 D, but not monotonically
  runs[3].analysis.erase("A6_jams");
  EXPECT_EQ(verdict(runs, 13), Verdict::disagree);
}

TEST(Validation, F14Bursts) {
  auto runs = paper_like_runs();
  for (auto& r : runs) r.analysis["A7_bursts"] = {{"n_peaks", 0}, {"rate_hz", 0.0}};
  EXPECT_EQ(verdict(runs, 14), Verdict::disagree);
  runs[0].analysis["A7_bursts"] = {{"n_peaks", 1}, {"rate_hz", 10.0}};
  EXPECT_EQ(verdict(runs, 14), Verdict::partly);
  // the backward part is shown beside the verdict, not judged
  runs[0].analysis["A7_bursts"]["backward"] = {{"n_peaks", 5}, {"min_px", -4.0}, {"ux_min_over_U", -6.0}};
  const auto r = validate_runs(runs, paper_findings(), "f");
  EXPECT_EQ(finding(r, 14).verdict, Verdict::partly);
  ASSERT_EQ(finding(r, 14).quantities.size(), 5u);
  EXPECT_EQ(finding(r, 14).quantities[4].name, "fastest backward clump u_x/U");
  EXPECT_DOUBLE_EQ(finding(r, 14).quantities[4].by_gap[0].stat.mean, -6.0);
}

TEST(Validation, F15Segregation) {
  auto runs = paper_like_runs();
  for (auto& r : runs) r.analysis["A8_segregation"] = segregation(0.9, 1.2);
  EXPECT_EQ(verdict(runs, 15), Verdict::disagree);
  for (auto& r : runs) r.analysis.erase("A8_segregation");
  EXPECT_EQ(verdict(runs, 15), Verdict::not_measured);
}

TEST(Validation, MissingGapsAreNotMeasured) {
  auto runs = paper_like_runs();
  runs.resize(1);  // only 1.5 D
  const auto r = validate_runs(runs, paper_findings(), "findings.json");
  EXPECT_EQ(finding(r, 1).verdict, Verdict::partly);        // agrees at 1.5 D; 2, 2.5, 3 not run
  EXPECT_EQ(finding(r, 3).verdict, Verdict::not_measured);  // needs 3 D
  EXPECT_EQ(finding(r, 6).verdict, Verdict::not_measured);  // one gap: no fit
  EXPECT_EQ(finding(r, 7).verdict, Verdict::not_measured);
  EXPECT_EQ(finding(r, 10).verdict, Verdict::not_measured);
  EXPECT_EQ(finding(r, 9).verdict, Verdict::agree);
  const auto& c = finding(r, 1).checks;
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c[1].status, CheckStatus::not_measured);
  // A run without any analysis makes every finding not measured rather than guessed.
  const auto empty = validate_runs({run(summary(1.5))}, paper_findings(), "findings.json");
  for (const auto& f : empty.findings) EXPECT_EQ(f.verdict, Verdict::not_measured) << "F" << f.id;
}

TEST(Validation, BadFindingsFile) {
  json f = paper_findings();
  f["findings"].push_back({{"id", 16}, {"analysis", "A1"}, {"text", "x"}});
  EXPECT_NE(input_error([&] { check_findings(f, "f.json"); }).find("f.json: findings[15]: unknown finding id 16"), std::string::npos);
  f = paper_findings();
  f["findings"][0].erase("value");
  EXPECT_NE(input_error([&] { check_findings(f, "f.json"); }).find("(id 1): key 'value' must be a number"), std::string::npos);
  f = paper_findings();
  f["findings"][8]["mean_over_D"] = {5.0, 4.0};
  EXPECT_NE(input_error([&] { check_findings(f, "f.json"); }).find("'mean_over_D' must be [lo, hi]"), std::string::npos);
  f = paper_findings();
  f["findings"][1]["analysis"] = "A7";
  EXPECT_NE(input_error([&] { check_findings(f, "f.json"); }).find("checked by A1"), std::string::npos);
  f = paper_findings();
  f["findings"].push_back(f["findings"][0]);
  EXPECT_NE(input_error([&] { check_findings(f, "f.json"); }).find("listed twice"), std::string::npos);
  EXPECT_NE(input_error([&] { check_findings(json::array(), "f.json"); }).find("f.json: not a JSON object"), std::string::npos);
  EXPECT_NE(input_error([&] { check_findings(json::object(), "f.json"); }).find("'findings' must be an array"), std::string::npos);
}

TEST(Validation, BadRunSummary) {
  EXPECT_NE(input_error([&] { validate_runs({run(json{{"gap_over_D", 1.5}})}, paper_findings(), "f"); }), "");
  ValidationRun r = run(summary(1.5));
  r.analysis.erase("gap_over_D");
  EXPECT_NE(input_error([&] { validate_runs({r}, paper_findings(), "f"); }).find(r.analysis_name + ": missing key 'gap_over_D'"),
            std::string::npos);
  r = run(summary(1.5));
  r.analysis["A7_bursts"] = {{"n_peaks", "many"}};
  EXPECT_NE(input_error([&] { validate_runs({r}, paper_findings(), "f"); }).find("key 'A7_bursts.n_peaks' must be a number"),
            std::string::npos);
}

TEST(Validation, MarkdownLinksFiguresAndKeepsProse) {
  auto runs = paper_like_runs();
  runs[0].analysis["A7_bursts"] = {{"n_peaks", 1}, {"rate_hz", 100.0}};  // F14 partly
  const auto r = validate_runs(runs, paper_findings(), "findings.json");
  const std::string md = validation_markdown(r, {"fig09_before_blade_by_gap.png"}, "validation", "spreadlab validate x", "My prose.\n");
  EXPECT_NE(md.find("![F1: fig09_before_blade_by_gap.png](validation/fig09_before_blade_by_gap.png)"), std::string::npos);
  EXPECT_NE(md.find("_Figure fig10_under_blade_by_gap.png not available"), std::string::npos);
  EXPECT_NE(md.find("## Investigation of disagreements"), std::string::npos);
  EXPECT_NE(md.find("- [F14](#f14)"), std::string::npos);
  EXPECT_NE(md.find("abc1234"), std::string::npos);  // the commit of the runs
  EXPECT_EQ(carry_prose(md), "My prose.\n");
  EXPECT_EQ(carry_prose("no markers"), "");
  const json j = validation_json(r);
  EXPECT_EQ(j["findings"].size(), 15u);
  EXPECT_EQ(j["verdicts"]["partly"], 1);
  EXPECT_EQ(j["verdicts"]["agree"], 14);
  EXPECT_NE(validation_values_csv(r).find("1,u_x/U at H = δ,U,1.5,1,0.86"), std::string::npos);
  EXPECT_NE(validation_findings_csv(r).find("14,A7,partly,"), std::string::npos);
}

TEST(Validation, LoadsRunAndSweepDirectories) {
  const fs::path root = fs::temp_directory_path() / ("spreadlab-test-validate-" + std::to_string(::getpid()));
  fs::remove_all(root);
  auto write = [](const fs::path& p, const std::string& s) {
    fs::create_directories(p.parent_path());
    std::ofstream(p) << s;
  };
  json s = summary(1.5);
  s["A7_bursts"] = {{"n_peaks", 4}, {"rate_hz", 40.0}};
  write(root / "sweep/g1.5/analysis/summary.json", s.dump());
  write(root / "sweep/g1.5/analysis/fig17_wake.png", "PNG");
  write(root / "sweep/g1.5/summary.json", R"({"seed": 7, "clumps": 100})");
  write(root / "sweep/g1.5/scene.toml", "[powder]\nshape = \"clumps\"  # comment\n[run]\nlayer_length_over_D = 30.0\n");
  write(root / "sweep/sweep.json", R"({"runs": [{"dir": "g1.5", "status": "done"}, {"dir": "g2", "status": "failed"}]})");
  std::vector<std::string> warnings;
  const auto runs = load_validation_inputs({(root / "sweep").string(), (root / "sweep/g1.5").string()}, &warnings);
  ASSERT_EQ(runs.size(), 1u);  // named twice, counted once
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("g2 (status failed) has no analysis/summary.json"), std::string::npos);
  EXPECT_EQ(runs[0].run["seed"], 7);
  EXPECT_TRUE(runs[0].figures.count("fig17_wake.png"));
  const auto r = validate_runs(runs, paper_findings(), "f");
  EXPECT_EQ(r.runs[0]["scene_shape"], "clumps");
  EXPECT_EQ(r.runs[0]["scene_layer_length_over_D"], "30.0");
  ASSERT_EQ(r.copies.size(), 1u);
  EXPECT_EQ(runs[0].label, "gap1.5-seed7");  // no state hash in this summary
  EXPECT_EQ(r.copies[0].name, "runs/gap1.5-seed7/analysis/fig17_wake.png");
  const OutputSet out = validation_outputs(runs, paper_findings(), "f", "cmd", "");
  std::set<std::string> names;
  for (const auto& f : out.files) names.insert(f.name);
  for (const char* n : {"validation.md", "validation/validation.json", "validation/values.csv", "validation/findings.csv",
                        "validation/deposit.csv", "validation/runs/gap1.5-seed7/analysis/fig17_wake.png",
                        "validation/runs/gap1.5-seed7/archive.json", "validation/runs/gap1.5-seed7/analysis/summary.json",
                        "validation/runs/gap1.5-seed7/summary.json", "validation/runs/gap1.5-seed7/scene.toml"})
    EXPECT_TRUE(names.count(n)) << n;

  write(root / "bare/summary.json", "{}");
  EXPECT_NE(input_error([&] { load_validation_inputs({(root / "bare").string()}, nullptr); })
                .find("bare/analysis/summary.json: missing (run `spreadlab analyze"),
            std::string::npos);
  write(root / "badjson/analysis/summary.json", "{");
  EXPECT_NE(input_error([&] { load_validation_inputs({(root / "badjson").string()}, nullptr); }).find("invalid JSON"), std::string::npos);
  EXPECT_NE(input_error([&] { load_validation_inputs({(root / "nothing").string()}, nullptr); }).find("not a directory"), std::string::npos);
  fs::remove_all(root);
}

// The report's archive (FIG_DIR/runs/<label>/) regenerates the same report once the run
// directories are gone; a live run and its archived copy (same label and state hash) count once;
// two different runs with one label stay apart.
TEST(Validation, ArchiveRegeneratesTheReportAndCountsACopyOnce) {
  const fs::path root = fs::temp_directory_path() / ("spreadlab-test-archive-" + std::to_string(::getpid()));
  fs::remove_all(root);
  auto write = [](const fs::path& p, const std::string& s) {
    fs::create_directories(p.parent_path());
    std::ofstream(p) << s;
  };
  auto runs_in = paper_like_runs();
  for (size_t i = 0; i < runs_in.size(); ++i) {
    const fs::path d = root / "live" / ("g" + std::to_string(i));
    write(d / "analysis/summary.json", runs_in[i].analysis.dump());
    write(d / "analysis/patch_map.png", "PNG" + std::to_string(i));
    write(d / "summary.json", json({{"seed", 1}, {"state_hash", "0123456789abcdef"}, {"commit", "abc1234"}}).dump());
    write(d / "scene.toml", "[powder]\nshape = \"clumps\"\n");
  }
  const auto live = load_validation_inputs({(root / "live/g0").string(), (root / "live/g1").string(), (root / "live/g2").string(),
                                            (root / "live/g3").string()},
                                           nullptr);
  ASSERT_EQ(live.size(), 4u);
  EXPECT_EQ(live[0].label, "gap1.5-seed1-01234567");
  const OutputSet first = validation_outputs(live, paper_findings(), "f", "cmd", "");
  for (const auto& f : first.files) write(root / "docs" / f.name, f.bytes);
  const fs::path arch = root / "docs/validation/runs";
  ASSERT_TRUE(fs::is_regular_file(arch / "gap1.5-seed1-01234567/analysis/patch_map.png"));
  EXPECT_NE(first.files[0].bytes.size(), 0u);

  // From the archive alone: the same verdicts and the same figures, and where each run came from.
  fs::remove_all(root / "live");
  std::vector<std::string> warnings;
  const auto archived = load_validation_inputs({arch.string()}, &warnings);
  ASSERT_EQ(archived.size(), 4u);
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(archived[0].archived_from, (root / "live/g0").string());
  const auto a = validate_runs(live, paper_findings(), "f"), b = validate_runs(archived, paper_findings(), "f");
  for (int id = 1; id <= 15; ++id) EXPECT_EQ(finding(a, id).verdict, finding(b, id).verdict) << id;
  EXPECT_EQ(finding(a, 8).figures, finding(b, 8).figures);
  EXPECT_EQ(b.runs[0]["archived_from"], (root / "live/g0").string());
  const OutputSet second = validation_outputs(archived, paper_findings(), "f", "cmd", "");
  std::map<std::string, std::string> f1, f2;
  for (const auto& f : first.files) f1[f.name] = f.bytes;
  for (const auto& f : second.files) f2[f.name] = f.bytes;
  for (const char* n : {"validation/runs/gap2-seed1-01234567/analysis/patch_map.png", "validation/runs/gap2-seed1-01234567/archive.json",
                        "validation/runs/gap2-seed1-01234567/analysis/summary.json", "validation/values.csv", "validation/findings.csv"})
    EXPECT_EQ(f1[n], f2[n]) << n;

  // The archive plus a live copy of one of its runs: counted once, with a warning.
  const fs::path again = root / "again";
  write(again / "analysis/summary.json", runs_in[0].analysis.dump());
  write(again / "summary.json", json({{"seed", 1}, {"state_hash", "0123456789abcdef"}}).dump());
  warnings.clear();
  EXPECT_EQ(load_validation_inputs({arch.string(), again.string()}, &warnings).size(), 4u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("is the same run as"), std::string::npos);
  // Another run with the same gap and seed but another state hash: a second seed-like entry.
  write(again / "summary.json", json({{"seed", 1}, {"state_hash", "01234567ffffffff"}}).dump());
  const auto both = load_validation_inputs({arch.string(), again.string()}, nullptr);
  ASSERT_EQ(both.size(), 5u);
  EXPECT_EQ(both[4].label, "gap1.5-seed1-01234567-2");
  fs::remove_all(root);
}
