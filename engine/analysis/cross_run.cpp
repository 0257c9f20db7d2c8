#include "engine/analysis/cross_run.h"

#include <algorithm>
#include <cstdlib>

#include "engine/analysis/csv.h"
#include "engine/analysis/deposit_fit.h"
#include "engine/analysis/figures.h"
#include "engine/util/errors.h"

namespace spreadlab::analysis {
namespace {

void add_plot(OutputSet& out, const std::string& file, const PlotSpec& spec) {
  std::string err;
  if (auto png = render_plot(spec, &err)) out.add(file, std::move(*png));
  else out.warnings.push_back("warning: " + file + " not drawn: " + err);
}

std::optional<Profile> profile_of(const nlohmann::json& s, const char* key) {
  if (!s.contains(key) || !s[key].contains("profile")) return std::nullopt;
  const auto& p = s[key]["profile"];
  Profile r;
  r.coordinate = p.value("coordinate", "");
  r.pos_over_D = p.at("pos_over_D").get<std::vector<double>>();
  r.ux_over_U = p.at("ux_over_U").get<std::vector<double>>();
  r.samples = p.at("samples").get<std::vector<double>>();
  return r;
}

std::map<double, double> by_length(const nlohmann::json& obj) {
  std::map<double, double> m;
  for (const auto& [k, v] : obj.items()) m[std::strtod(k.c_str(), nullptr)] = v.get<double>();
  return m;
}

}  // namespace

OutputSet cross_run_analysis(const std::vector<nlohmann::json>& runs_in) {
  OutputSet out;
  std::vector<nlohmann::json> runs;
  for (const auto& r : runs_in) {
    if (!r.contains("gap_over_D") || !r["gap_over_D"].is_number())
      throw InputError("cross-run analysis: a run summary has no numeric 'gap_over_D'");
    runs.push_back(r);
  }
  std::stable_sort(runs.begin(), runs.end(), [](const auto& a, const auto& b) {
    return a["gap_over_D"].template get<double>() < b["gap_over_D"].template get<double>();
  });
  nlohmann::json sweep;
  nlohmann::json per = nlohmann::json::array();

  // A3.
  std::vector<double> gaps, vols;
  std::string csv = "gap_over_D,deposited_volume_m3\n";
  for (const auto& r : runs)
    if (r.contains("A3_deposit")) {
      gaps.push_back(r["gap_over_D"].get<double>());
      vols.push_back(r["A3_deposit"].at("deposited_volume_m3").get<double>());
      csv += nlohmann::json(gaps.back()).dump() + "," + nlohmann::json(vols.back()).dump() + "\n";
    }
  std::optional<DepositFit> fit;
  try {
    fit = fit_deposit(gaps, vols);
  } catch (const InputError& e) {
    out.warnings.push_back(std::string("warning: A3 fit skipped: ") + e.what());
  }
  if (fit)
    sweep["A3_fit"] = {{"a_m3_per_gap_over_D", fit->a}, {"delta_c_over_D", fit->delta_c_over_D},
                       {"r2", fit->r2}, {"points", fit->points}};
  else
    sweep["A3_fit"] = nullptr;
  out.add("deposit_vs_gap.csv", csv);
  if (!gaps.empty()) add_plot(out, "fig12_deposit_vs_gap.png", fig12_deposit(gaps, vols, fit));

  // Curves of every run.
  std::vector<ProfileCurve> before, under;
  std::vector<LegendRow> legends;
  std::vector<LengthCurve> freq, prob;
  std::vector<JamCurve> jams;
  for (const auto& r : runs) {
    const double g = r["gap_over_D"].get<double>();
    nlohmann::json row = {{"gap_over_D", g}};
    if (auto p = profile_of(r, "A1_before_blade")) before.push_back({g, *p});
    if (auto p = profile_of(r, "A2_under_blade")) under.push_back({g, *p});
    if (r.contains("A4_A5_A9_patches")) {
      const auto& pj = r["A4_A5_A9_patches"];
      legends.push_back({g, pj.at("legends_x_over_D").get<std::vector<double>>()});
      freq.push_back({g, by_length(pj.at("frequency_hz_by_length"))});
      prob.push_back({g, by_length(pj.value("probability_by_length", nlohmann::json::object()))});
      for (const char* k : {"n_patches", "longest_over_D", "mean_length_over_D", "coverage", "solid_fraction_mean"})
        if (pj.contains(k)) row[k] = pj[k];
    }
    if (r.contains("A6_jams")) {
      const auto& jj = r["A6_jams"];
      JamCurve c;
      c.gap_over_D = g;
      const auto& h = jj.at("frequency_hz_by_duration");
      for (size_t i = 0; i < h.size(); ++i) {
        c.centre_over_t0.push_back(0.5 * (h[i].at("lo_over_t0").get<double>() + h[i].at("hi_over_t0").get<double>()));
        c.hz.push_back(h[i].at("hz").get<double>());
        double b = 0;
        if (jj.contains("poisson_baseline") && i < jj["poisson_baseline"]["frequency_hz_by_duration"].size())
          b = jj["poisson_baseline"]["frequency_hz_by_duration"][i].at("hz").get<double>();
        c.baseline_hz.push_back(b);
      }
      if (jj.contains("exp_fit") && jj["exp_fit"].is_object())
        c.fit = ExpFit{jj["exp_fit"].at("A_hz").get<double>(), jj["exp_fit"].at("tau_over_t0").get<double>(), 0};
      jams.push_back(c);
      for (const char* k : {"n_jams", "max_duration_over_t0", "n_long_jams", "exp_fit"})
        if (jj.contains(k)) row[k] = jj[k];
    }
    if (r.contains("A7_bursts")) row["n_bursts"] = r["A7_bursts"].value("n_peaks", 0);
    per.push_back(row);
  }
  sweep["runs"] = per;
  if (!before.empty()) add_plot(out, "fig09_before_blade_by_gap.png", fig09_before_blade(before));
  if (!under.empty()) add_plot(out, "fig10_under_blade_by_gap.png", fig10_under_blade(under));
  if (!legends.empty()) add_plot(out, "fig13_legends_by_gap.png", fig13_legends(legends));
  if (!freq.empty()) add_plot(out, "fig14_patch_frequency_by_gap.png", fig14_patch_frequency(freq));
  if (!prob.empty()) add_plot(out, "fig15_patch_probability_by_gap.png", fig15_patch_probability(prob));
  if (!jams.empty()) add_plot(out, "fig16_jams_by_gap.png", fig16_jams(jams, false));
  out.add("sweep_summary.json", sweep.dump(2) + "\n");
  return out;
}

std::vector<nlohmann::json> read_run_summaries(const std::vector<std::string>& dirs) {
  std::vector<nlohmann::json> v;
  for (const auto& d : dirs) {
    const std::string p = d + "/analysis/summary.json";
    try {
      v.push_back(nlohmann::json::parse(read_text_file(p)));
    } catch (const nlohmann::json::parse_error& e) {
      throw InputError(p + ": invalid JSON: " + e.what());
    }
  }
  return v;
}

}  // namespace spreadlab::analysis
