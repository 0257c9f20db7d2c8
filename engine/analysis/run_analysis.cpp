#include "engine/analysis/run_analysis.h"

#include <cmath>
#include <filesystem>
#include <optional>

#include "engine/analysis/bursts.h"
#include "engine/analysis/csv.h"
#include "engine/analysis/figures.h"
#include "engine/analysis/flow_csv.h"
#include "engine/analysis/heap_angle.h"
#include "engine/analysis/jams.h"
#include "engine/analysis/layer_csv.h"
#include "engine/analysis/patch_map.h"
#include "engine/analysis/patches.h"
#include "engine/analysis/plots.h"
#include "engine/analysis/profiles.h"
#include "engine/analysis/segregation.h"
#include "engine/util/errors.h"

namespace spreadlab::analysis {
namespace {

double number_key(const nlohmann::json& j, const std::string& key, const std::string& name) {
  if (!j.contains(key)) throw InputError(name + ": missing key '" + key + "'");
  if (!j[key].is_number()) throw InputError(name + ": key '" + key + "' must be a number");
  return j[key].get<double>();
}

bool exists(const std::string& p) { return std::filesystem::is_regular_file(p); }

void add_plot(OutputSet& out, const std::string& file, const PlotSpec& spec) {
  std::string err;
  if (auto png = render_plot(spec, &err)) out.add(file, std::move(*png));
  else out.warnings.push_back("warning: " + file + " not drawn: " + err);
}

}  // namespace

RunInfo parse_run_info(const nlohmann::json& j, const std::string& name) {
  if (!j.is_object()) throw InputError(name + ": not a JSON object");
  RunInfo r;
  r.D = number_key(j, "D", name);
  r.gap_over_D = number_key(j, "gap_over_D", name);
  r.speed = number_key(j, "speed", name);
  r.width_over_D = number_key(j, "width_over_D", name);
  if (j.contains("critical_gap_over_D")) r.critical_gap_over_D = number_key(j, "critical_gap_over_D", name);
  if (!(r.D > 0)) throw InputError(name + ": key 'D' must be > 0 (m)");
  if (!(r.speed > 0)) throw InputError(name + ": key 'speed' must be > 0 (m/s)");
  if (!(r.width_over_D > 0)) throw InputError(name + ": key 'width_over_D' must be > 0");
  if (j.contains("analysis_window")) {
    const auto& w = j["analysis_window"];
    const std::string wn = name + ": analysis_window";
    if (!w.is_object()) throw InputError(wn + " must be an object");
    r.has_window = true;
    r.x_from_over_D = number_key(w, "x_from_over_D", wn);
    r.x_to_over_D = number_key(w, "x_to_over_D", wn);
    r.t_start = number_key(w, "t_start", wn);
    r.t_end = number_key(w, "t_end", wn);
    if (!(r.x_to_over_D > r.x_from_over_D)) throw InputError(wn + ": x_to_over_D must exceed x_from_over_D");
    if (!(r.t_end > r.t_start)) throw InputError(wn + ": t_end must exceed t_start");
  }
  return r;
}

OutputSet analyse_run(const std::string& dir) {
  OutputSet out;
  const std::string sp = dir + "/summary.json";
  if (!std::filesystem::is_directory(dir)) throw InputError(dir + ": not a run directory");
  if (!exists(sp)) throw InputError(sp + ": missing (the run's summary with D, gap_over_D, speed, width_over_D)");
  nlohmann::json sj;
  try {
    sj = nlohmann::json::parse(read_text_file(sp));
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(sp + ": invalid JSON: " + e.what());
  }
  const RunInfo info = parse_run_info(sj, sp);
  const double t0 = info.t0(), D = info.D, gap = info.gap_over_D;
  if (!info.has_window)
    out.warnings.push_back("warning: " + sp + " has no analysis_window: using the whole layer and series");
  auto skip = [&](const std::string& file, const std::string& what) {
    out.warnings.push_back("warning: " + dir + "/" + file + " missing: " + what + " skipped");
  };

  nlohmann::json s;
  s["run"] = {{"D", D}, {"gap_over_D", gap}, {"speed", info.speed}, {"t0", t0}, {"width_over_D", info.width_over_D},
              {"critical_gap_over_D", info.critical_gap_over_D}};
  if (info.has_window)
    s["run"]["analysis_window"] = {{"x_from_over_D", info.x_from_over_D}, {"x_to_over_D", info.x_to_over_D},
                                   {"t_start", info.t_start}, {"t_end", info.t_end}};
  s["gap_over_D"] = gap;
  nlohmann::json skipped = nlohmann::json::array();

  // A1, A2.
  for (int which = 0; which < 2; ++which) {
    const std::string file = which == 0 ? "profile_before.csv" : "profile_under.csv";
    const std::string coord = which == 0 ? "H_over_D" : "l_over_D";
    const std::string key = which == 0 ? "A1_before_blade" : "A2_under_blade";
    if (!exists(dir + "/" + file)) { skip(file, which == 0 ? "A1" : "A2"); skipped.push_back(key); continue; }
    Profile p = read_profile_csv(dir + "/" + file, coord);
    nlohmann::json j = which == 0 ? to_json(summarize_before(p, gap)) : to_json(summarize_under(p));
    j["profile"] = profile_json(p);
    s[key] = j;
    std::string csv = coord + ",ux_over_U,samples\n";
    for (size_t i = 0; i < p.pos_over_D.size(); ++i)
      csv += nlohmann::json(p.pos_over_D[i]).dump() + "," + nlohmann::json(p.ux_over_U[i]).dump() + "," +
             nlohmann::json(p.samples[i]).dump() + "\n";
    out.add(file, csv);
    std::vector<ProfileCurve> c{{gap, p}};
    add_plot(out, which == 0 ? "fig09_before_blade.png" : "fig10_under_blade.png",
             which == 0 ? fig09_before_blade(c) : fig10_under_blade(c));
  }

  // A3, A4, A5, A9, A8 (layer).
  std::vector<Composition> parts;
  if (exists(dir + "/layer.csv")) {
    Layer layer = read_layer_csv(dir + "/layer.csv");
    PatchParams pp;
    pp.D = D;
    pp.gap_over_D = gap;
    pp.critical_gap_over_D = info.critical_gap_over_D;
    pp.width_over_D = info.width_over_D;
    pp.spread_speed = info.speed;
    if (info.has_window) {
      pp.x_from_over_D = info.x_from_over_D;
      pp.x_to_over_D = info.x_to_over_D;
      pp.spread_time_s = info.t_end - info.t_start;
    }
    PatchResult pr = analyse_patches(layer, pp);
    s["A4_A5_A9_patches"] = patches_json(pr);
    s["A3_deposit"] = {{"deposited_volume_m3", pr.deposited_volume_m3},
                       {"deposited_volume_over_D3", pr.deposited_volume_m3 / (D * D * D)},
                       {"clumps", pr.clumps_in_window},
                       {"note", "the fit V = a (delta - delta_c) needs runs at several gaps (sweep)"}};
    s["A9_layer_quality"] = {{"solid_fraction_mean", pr.solid_fraction_mean},
                             {"solid_fraction_std", pr.solid_fraction_std}, {"coverage", pr.coverage}};
    if (std::isfinite(pr.mean_height_over_D)) s["A9_layer_quality"]["mean_height_over_D"] = pr.mean_height_over_D;
    out.add("patches.json", patches_json(pr).dump(2) + "\n");
    out.add("patches.csv", patches_csv(pr));
    out.add("patch_lengths.csv", patch_lengths_csv(pr));
    std::string leg = "x_over_D\n";
    for (double x : pr.legends_x_over_D) leg += nlohmann::json(x).dump() + "\n";
    out.add("legends.csv", leg);
    out.add("deposit.csv", "gap_over_D,deposited_volume_m3,clumps\n" + nlohmann::json(gap).dump() + "," +
                               nlohmann::json(pr.deposited_volume_m3).dump() + "," +
                               std::to_string(pr.clumps_in_window) + "\n");
    out.add("patch_map.png", patch_map_png(layer, pr));
    LengthCurve freq{gap, {}}, prob{gap, {}};
    for (const auto& [len, n] : pr.count_by_length) {
      freq.by_length[len] = n / pr.spread_time_s;
      prob.by_length[len] = static_cast<double>(n) / pr.patches.size();
    }
    add_plot(out, "fig13_legends.png", fig13_legends({{gap, pr.legends_x_over_D}}));
    add_plot(out, "fig14_patch_frequency.png", fig14_patch_frequency({freq}));
    add_plot(out, "fig15_patch_probability.png", fig15_patch_probability({prob}));
    parts.push_back(composition(layer, "layer", 10e-6, pr.x_from_over_D * D, pr.x_to_over_D * D));
  } else {
    skip("layer.csv", "A3, A4, A5, A9");
    for (const char* k : {"A3_deposit", "A4_A5_A9_patches", "A9_layer_quality"}) skipped.push_back(k);
  }

  // A8.
  for (const char* hf : {"heap_initial.csv", "heap.csv"}) {
    const std::string p = dir + "/" + hf;
    if (!exists(p)) continue;
    std::string label = hf;
    label = label.substr(0, label.size() - 4);
    parts.push_back(composition(read_layer_csv(p), label));
  }
  if (parts.size() >= 2) {
    s["A8_segregation"] = segregation_json(parts);
    out.add("segregation.csv", segregation_csv(parts));
    add_plot(out, "fig_segregation.png", fig_segregation(parts));
  } else {
    out.warnings.push_back("warning: A8 skipped: needs layer.csv and heap.csv or heap_initial.csv in " + dir);
    skipped.push_back("A8_segregation");
  }

  // A6.
  if (exists(dir + "/flow.csv")) {
    FlowSeries f = read_flow_csv(dir + "/flow.csv");
    if (info.has_window) f = restrict_flow(f, info.t_start, info.t_end);
    JamParams jp;
    jp.t0 = t0;
    JamResult jr = analyse_jams(f, jp);
    s["A6_jams"] = jams_json(jr);
    out.add("jams.json", jams_json(jr).dump(2) + "\n");
    out.add("jams.csv", jams_csv(jr));
    out.add("jam_histogram.csv", jam_histogram_csv(jr));
    add_plot(out, "fig16_jams.png", fig16_jams({jam_curve(gap, jr)}, true));
  } else {
    skip("flow.csv", "A6");
    skipped.push_back("A6_jams");
  }

  // A7.
  if (exists(dir + "/wake.csv")) {
    WakeSeries w = read_wake_csv(dir + "/wake.csv");
    if (info.has_window) w = restrict_wake(w, info.t_start, info.t_end);
    BurstResult br = analyse_bursts(w);
    s["A7_bursts"] = bursts_json(br, t0);
    out.add("bursts.csv", bursts_csv(br));
    std::optional<WakeDetail> detail;
    if (exists(dir + "/wake_detail.csv")) {  // runs of older versions have none
      detail = read_wake_detail_csv(dir + "/wake_detail.csv");
      if (info.has_window) detail = restrict_wake_detail(*detail, info.t_start, info.t_end);
      s["A7_bursts"]["backward"] = backward_json(analyse_backward(*detail), t0);
    }
    add_plot(out, "fig17_wake.png", fig17_wake(w, br, t0, gap, detail ? &*detail : nullptr));
  } else {
    skip("wake.csv", "A7");
    skipped.push_back("A7_bursts");
  }

  // A10.
  if (exists(dir + "/heap_angle.csv")) {  // runs of older versions have none
    HeapAngleSeries h = read_heap_angle_csv(dir + "/heap_angle.csv");
    if (info.has_window) h = restrict_heap_angle(h, info.t_start, info.t_end);
    const HeapAngleResult hr = analyse_heap_angle(h);
    if (hr.samples > 0) {
      s["A10_heap_angle"] = heap_angle_json(hr);
    } else {
      out.warnings.push_back("warning: A10 skipped: no heap slope in the analysed window of " + dir + "/heap_angle.csv");
      skipped.push_back("A10_heap_angle");
    }
  } else {
    skipped.push_back("A10_heap_angle");
  }

  s["skipped"] = skipped;
  nlohmann::json files = nlohmann::json::array();
  for (const auto& f : out.files) files.push_back(f.name);
  files.push_back("summary.json");
  s["files"] = files;
  out.add("summary.json", s.dump(2) + "\n");
  return out;
}

}  // namespace spreadlab::analysis
