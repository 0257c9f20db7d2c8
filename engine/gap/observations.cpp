#include "engine/gap/observations.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include "engine/analysis/csv.h"
#include "engine/analysis/flow_csv.h"
#include "engine/analysis/run_analysis.h"
#include "engine/gap/stats.h"
#include "engine/util/atomic_file.h"
#include "engine/util/errors.h"

namespace spreadlab::gap {

namespace {
std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}
}  // namespace

const std::vector<ObservableInfo>& observables() {
  static const std::vector<ObservableInfo> v = {
      {"deposited_volume_per_area", "m", "A3", "layer", false},
      {"layer_solid_fraction", "-", "A9", "layer", false},
      {"coverage", "-", "A4/A9", "layer", false},
      {"patch_frequency_hz", "Hz", "A5", "layer", false},
      {"mean_patch_length_over_D", "-", "A5", "layer", false},
      {"jam_frequency_hz", "Hz", "A6", "flow", false},
      {"mean_jam_duration_over_t0", "-", "A6", "flow", false},
      {"long_jam_frequency_hz", "Hz", "A6", "flow", false},
      {"mass_flow_rate", "kg/s", "A6", "flow", false},
      {"ux_before_blade", "-", "A1", "heap", true},
      {"ux_under_blade", "-", "A2", "under_blade", true},
      {"layer_mean_dv_um", "um", "A8", "layer", false},
      {"layer_mean_height_over_D", "-", "A9", "layer", false},
      {"heap_angle_deg", "deg", "A10", "heap", false},
  };
  return v;
}

const ObservableInfo* find_observable(const std::string& name) {
  for (const auto& o : observables())
    if (o.name == name) return &o;
  return nullptr;
}

namespace {
std::string known_observable_names() {
  std::string known;
  for (const auto& i : observables()) known += (known.empty() ? "" : ", ") + i.name;
  return known;
}
}  // namespace

void check_observable_names(const std::vector<std::string>& names, const std::string& where) {
  for (const auto& name : names)
    if (!find_observable(name))
      throw InputError(where + ": unknown observable '" + name + "' (known: " + known_observable_names() + ")");
}

void keep_observables(std::vector<Observation>& items, const std::vector<std::string>& only) {
  if (only.empty()) return;
  std::erase_if(items, [&](const Observation& o) { return std::find(only.begin(), only.end(), o.observable) == only.end(); });
}

std::string Observation::noise_group() const {
  // appended piece by piece: the one-expression form trips GCC 12's false -Wrestrict (PR 105651)
  std::string g = observable;
  if (at_over_D) {
    g += '@';
    g += fmt(*at_over_D);
  }
  g += ",U=";
  g += fmt(speed);
  return g;
}
std::string Observation::condition() const { return "gap=" + fmt(gap_over_D) + ",U=" + fmt(speed); }
std::string Observation::key() const {
  return observable + "@" + condition() + (at_over_D ? ",at=" + fmt(*at_over_D) : "");
}

Observations parse_observations(const nlohmann::json& j, const std::string& name) {
  Observations o;
  if (!j.is_object()) throw InputError(name + ": not a JSON object with an \"observations\" array");
  if (j.contains("description") && j["description"].is_string()) o.description = j["description"];
  if (!j.contains("observations") || !j["observations"].is_array())
    throw InputError(name + ": missing \"observations\" array");
  std::set<std::string> seen;
  for (size_t i = 0; i < j["observations"].size(); ++i) {
    const auto& e = j["observations"][i];
    std::string where = name + ": observations[" + std::to_string(i) + "]";
    if (!e.is_object()) throw InputError(where + ": not an object");
    if (!e.contains("observable") || !e["observable"].is_string())
      throw InputError(where + ": missing \"observable\"");
    Observation ob;
    ob.observable = e["observable"];
    where += " (" + ob.observable + ")";
    const ObservableInfo* info = find_observable(ob.observable);
    if (!info) throw InputError(where + ": unknown observable (known: " + known_observable_names() + ")");
    auto number = [&](const char* k, bool required, double& out) {
      if (!e.contains(k)) {
        if (required) throw InputError(where + ": missing \"" + std::string(k) + "\"");
        return false;
      }
      if (!e[k].is_number() || !std::isfinite(e[k].get<double>()))
        throw InputError(where + ": \"" + std::string(k) + "\" is not a finite number");
      out = e[k].get<double>();
      return true;
    };
    number("gap_over_D", true, ob.gap_over_D);
    number("speed", true, ob.speed);
    number("value", true, ob.value);
    number("sigma", true, ob.sigma);
    if (ob.gap_over_D <= 0) throw InputError(where + ": \"gap_over_D\" must be > 0");
    if (ob.speed <= 0) throw InputError(where + ": \"speed\" must be > 0 (m/s)");
    if (ob.sigma < 0) throw InputError(where + ": \"sigma\" is negative (" + fmt(ob.sigma) + ")");
    if (ob.sigma == 0) throw InputError(where + ": \"sigma\" is 0 (every measurement has an uncertainty)");
    double at = 0;
    if (number("at_over_D", false, at)) ob.at_over_D = at;
    if (info->profile && !ob.at_over_D)
      throw InputError(where + ": a profile observable needs \"at_over_D\"");
    double n = 0;
    if (number("n", false, n)) {
      // checked before the cast: a double outside int's range converts to int undefinedly
      // (found by fuzz_observations: "n": 3.2e10)
      if (!(n >= 1 && n <= 1e6 && n == std::floor(n)))
        throw InputError(where + ": \"n\" (replicates) must be a whole number from 1 to 1e6, not " + fmt(n));
      ob.n = static_cast<int>(n);
    }
    if (number("spread", false, ob.spread) && ob.spread < 0)
      throw InputError(where + ": \"spread\" (standard deviation) is negative (" + fmt(ob.spread) + ")");
    if (number("sigma_dof", false, ob.sigma_dof) && ob.sigma_dof < 0)
      throw InputError(where + ": \"sigma_dof\" (degrees of freedom) is negative (" + fmt(ob.sigma_dof) + ")");
    if (!seen.insert(ob.key()).second) throw InputError(where + ": duplicate of an earlier point " + ob.key());
    o.items.push_back(ob);
  }
  if (o.items.empty()) throw InputError(name + ": \"observations\" is empty");
  return o;
}

Observations read_observations(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(analysis::read_text_file(path));
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path + ": invalid JSON: " + e.what());
  }
  return parse_observations(j, path);
}

nlohmann::json to_json(const Observations& o) {
  nlohmann::json j;
  j["description"] = o.description;
  j["observations"] = nlohmann::json::array();
  for (const auto& ob : o.items) {
    nlohmann::json e = {{"observable", ob.observable}, {"gap_over_D", ob.gap_over_D}, {"speed", ob.speed}};
    if (ob.at_over_D) e["at_over_D"] = *ob.at_over_D;
    e["value"] = ob.value;
    e["sigma"] = ob.sigma;
    if (ob.n > 0) e["n"] = ob.n;
    if (ob.n > 1) e["spread"] = ob.spread;
    if (ob.sigma_dof > 0) e["sigma_dof"] = ob.sigma_dof;
    j["observations"].push_back(e);
  }
  return j;
}

void write_observations(const std::string& path, const Observations& o) {
  write_file_atomic(path, to_json(o).dump(2) + "\n");
}

const std::vector<double>& profile_points(const std::string& observable) {
  // before: 1.5 D too, the middle of the shear zone above the base (u/U rises from ~0.1 at 0.5 D
  // to ~1 at 2 D at the fast tier), where friction and cohesion change the profile most
  static const std::vector<double> before{0.5, 1.0, 1.5, 2.0}, under{-7.0, -3.0, 1.0, 5.0}, none;
  if (observable == "ux_before_blade") return before;
  if (observable == "ux_under_blade") return under;
  return none;
}

namespace {
const nlohmann::json* path(const nlohmann::json& j, std::initializer_list<const char*> keys) {
  const nlohmann::json* p = &j;
  for (const char* k : keys) {
    if (!p->is_object() || !p->contains(k)) return nullptr;
    p = &(*p)[k];
  }
  return p;
}
bool num(const nlohmann::json& j, std::initializer_list<const char*> keys, double& out) {
  const nlohmann::json* p = path(j, keys);
  if (!p || !p->is_number()) return false;
  out = p->get<double>();
  return std::isfinite(out);
}
// Linear interpolation of a profile (positions ascending); nullopt outside or without samples.
std::optional<double> interp(const nlohmann::json& prof, double at) {
  if (!prof.contains("pos_over_D") || !prof.contains("ux_over_U")) return std::nullopt;
  std::vector<double> x, y;
  for (size_t i = 0; i < prof["pos_over_D"].size(); ++i) {
    if (!prof["ux_over_U"][i].is_number()) continue;
    if (prof.contains("samples") && prof["samples"][i].is_number() && prof["samples"][i].get<double>() <= 0) continue;
    x.push_back(prof["pos_over_D"][i]);
    y.push_back(prof["ux_over_U"][i]);
  }
  if (x.size() < 2 || at < x.front() || at > x.back()) return std::nullopt;
  for (size_t i = 1; i < x.size(); ++i)
    if (at <= x[i]) {
      const double f = x[i] > x[i - 1] ? (at - x[i - 1]) / (x[i] - x[i - 1]) : 0;
      return y[i - 1] + f * (y[i] - y[i - 1]);
    }
  return std::nullopt;
}
}  // namespace

RunObservables extract_observables(const nlohmann::json& rs, const nlohmann::json& a, double mass_flow,
                                   const std::string& name) {
  RunObservables r;
  if (!num(rs, {"gap_over_D"}, r.gap_over_D) || !num(rs, {"speed"}, r.speed))
    throw InputError(name + ": summary.json lacks gap_over_D or speed");
  double D = 0, W = 0, x0 = 0, x1 = 0, t0 = 0, t1 = 0;
  num(rs, {"D"}, D);
  num(rs, {"width_over_D"}, W);
  const bool window = num(rs, {"analysis_window", "x_from_over_D"}, x0) && num(rs, {"analysis_window", "x_to_over_D"}, x1) &&
                      num(rs, {"analysis_window", "t_start"}, t0) && num(rs, {"analysis_window", "t_end"}, t1);
  const double T = window ? t1 - t0 : 0;
  r.window_s = T;
  double v = 0;
  if (num(a, {"A3_deposit", "deposited_volume_m3"}, v) && window && D > 0 && W > 0 && x1 > x0)
    r.scalar["deposited_volume_per_area"] = v / ((x1 - x0) * D * W * D);
  if (num(a, {"A9_layer_quality", "solid_fraction_mean"}, v)) r.scalar["layer_solid_fraction"] = v;
  if (num(a, {"A9_layer_quality", "coverage"}, v)) r.scalar["coverage"] = v;
  if (num(a, {"A9_layer_quality", "mean_height_over_D"}, v)) r.scalar["layer_mean_height_over_D"] = v;
  if (num(a, {"A4_A5_A9_patches", "n_patches"}, v) && T > 0) r.scalar["patch_frequency_hz"] = v / T;
  if (num(a, {"A4_A5_A9_patches", "mean_length_over_D"}, v)) r.scalar["mean_patch_length_over_D"] = v;
  if (const auto* jm = path(a, {"A6_jams"})) {
    if (num(*jm, {"n_jams"}, v) && T > 0) r.scalar["jam_frequency_hz"] = v / T;
    if (num(*jm, {"n_long_jams"}, v) && T > 0) r.scalar["long_jam_frequency_hz"] = v / T;
    double sum = 0;
    int n = 0;
    if (jm->contains("jams"))
      for (const auto& e : (*jm)["jams"])
        if (e.contains("duration_over_t0") && e["duration_over_t0"].is_number()) {
          sum += e["duration_over_t0"].get<double>();
          ++n;
        }
    r.scalar["mean_jam_duration_over_t0"] = n ? sum / n : 0.0;
  }
  if (std::isfinite(mass_flow) && mass_flow >= 0) r.scalar["mass_flow_rate"] = mass_flow;
  if (num(a, {"A8_segregation", "layer", "mean_d_v_m"}, v)) r.scalar["layer_mean_dv_um"] = v * 1e6;
  if (num(a, {"A10_heap_angle", "mean_deg"}, v)) r.scalar["heap_angle_deg"] = v;
  const std::pair<const char*, const char*> profs[] = {{"ux_before_blade", "A1_before_blade"},
                                                       {"ux_under_blade", "A2_under_blade"}};
  for (const auto& [obs, key] : profs)
    if (const auto* p = path(a, {key, "profile"}))
      for (double at : profile_points(obs))
        if (auto u = interp(*p, at)) r.profile[obs][at] = *u;
  return r;
}

RunObservables observe_run_dir(const std::string& dir) {
  namespace fs = std::filesystem;
  const std::string sp = dir + "/summary.json";
  if (!fs::exists(sp)) throw InputError(dir + ": not a run directory (no summary.json)");
  nlohmann::json rs, a;
  try {
    rs = nlohmann::json::parse(analysis::read_text_file(sp));
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(sp + ": invalid JSON: " + e.what());
  }
  const std::string ap = dir + "/analysis/summary.json";
  auto analyse = [&] {
    auto out = analysis::analyse_run(dir);
    out.write(dir + "/analysis");
  };
  auto read_analysis = [&] {
    try {
      a = nlohmann::json::parse(analysis::read_text_file(ap));
    } catch (const nlohmann::json::parse_error& e) {
      throw InputError(ap + ": invalid JSON: " + e.what());
    }
  };
  if (!fs::exists(ap)) analyse();
  read_analysis();
  // an analysis older than the layer's mean height (session 17): analysed again from the run's
  // files (deterministic: the other keys come out as they were)
  if (a.contains("A9_layer_quality") && !a["A9_layer_quality"].contains("mean_height_over_D") &&
      a.value("A4_A5_A9_patches", nlohmann::json::object()).value("clumps_in_window", 0) > 0) {
    analyse();
    read_analysis();
  }
  double mf = std::nan("");
  if (fs::exists(dir + "/flow.csv")) try {
    auto f = analysis::read_flow_csv(dir + "/flow.csv");
    double t0 = 0, t1 = 0;
    if (num(rs, {"analysis_window", "t_start"}, t0) && num(rs, {"analysis_window", "t_end"}, t1) && t1 > t0) {
      f = analysis::restrict_flow(f, t0, t1);
      double m = 0;
      for (double x : f.mass) m += x;
      mf = m / (t1 - t0);
    }
  } catch (const InputError& e) {  // an unreadable flow file costs mass_flow_rate only
    std::fprintf(stderr, "gap: warning: %s (mass_flow_rate left out)\n", e.what());
  }
  RunObservables r = extract_observables(rs, a, mf, sp);
  // One event per analysed window: the resolution of the frequency observables.
  return r;
}

namespace {
double abs_floor(const std::string& obs) {
  if (obs == "deposited_volume_per_area") return 1e-8;          // m
  if (obs == "layer_solid_fraction" || obs == "coverage") return 0.005;
  if (obs.find("frequency_hz") != std::string::npos) return 5.0;  // Hz
  if (obs == "mean_patch_length_over_D" || obs == "mean_jam_duration_over_t0") return 0.02;
  if (obs == "mass_flow_rate") return 1e-10;                    // kg/s
  if (obs == "layer_mean_dv_um") return 0.1;
  if (obs == "heap_angle_deg") return 0.5;                       // degrees
  return 0.01;  // ux/U
}
}  // namespace

double resolution_sd(const std::string& obs, double value, double T) {
  if (obs.find("frequency_hz") != std::string::npos && T > 0) return std::sqrt(std::max(std::abs(value) * T, 1.0)) / T;
  if (obs == "mean_patch_length_over_D") return 0.5;   // patches are whole 1 D legends
  if (obs == "mean_jam_duration_over_t0") return 0.01;  // one flow window
  return 0;
}

Observations combine_runs(const std::vector<RunObservables>& runs, double rel_floor, bool pool_spread) {
  struct Acc {
    Observation proto;
    std::vector<double> v;
    double T = 0;
  };
  std::map<std::string, Acc> acc;
  std::vector<std::string> order;
  auto add = [&](const RunObservables& r, const std::string& obs, std::optional<double> at, double val) {
    Observation o;
    o.observable = obs;
    o.gap_over_D = r.gap_over_D;
    o.speed = r.speed;
    o.at_over_D = at;
    const std::string k = o.key();
    if (!acc.count(k)) {
      acc[k].proto = o;
      order.push_back(k);
    }
    acc[k].v.push_back(val);
    acc[k].T = r.window_s;
  };
  for (const auto& r : runs) {
    for (const auto& info : observables()) {
      if (!info.profile) {
        auto it = r.scalar.find(info.name);
        if (it != r.scalar.end()) add(r, info.name, std::nullopt, it->second);
      } else if (auto it = r.profile.find(info.name); it != r.profile.end()) {
        for (const auto& [at, val] : it->second) add(r, info.name, at, val);
      }
    }
  }
  Observations out;
  std::vector<double> T;
  std::vector<bool> has_spread;  // more than one replicate
  std::vector<double> dof;       // degrees of freedom of each spread
  for (const auto& k : order) {
    const Acc& a = acc[k];
    Observation o = a.proto;
    const size_t n = a.v.size();
    double m = 0;
    for (double x : a.v) m += x;
    m /= n;
    double var = 0;
    for (double x : a.v) var += (x - m) * (x - m);
    o.value = m;
    o.n = static_cast<int>(n);
    o.spread = n > 1 ? std::sqrt(var / (n - 1)) : 0;
    out.items.push_back(o);
    T.push_back(a.T);
    has_spread.push_back(n > 1);
    dof.push_back(n > 1 ? static_cast<double>(n - 1) : 0.0);
  }
  if (pool_spread) {
    std::vector<std::string> grp;
    std::vector<double> sd;
    for (const auto& o : out.items) {
      grp.push_back(o.noise_group());
      sd.push_back(has_spread[grp.size() - 1] ? o.spread : std::nan(""));
    }
    sd = pooled_sd(grp, sd);
    std::map<std::string, double> group_dof;  // the pool's degrees of freedom: every member's own
    for (size_t i = 0; i < grp.size(); ++i) group_dof[grp[i]] += dof[i];
    for (size_t i = 0; i < sd.size(); ++i)
      if (std::isfinite(sd[i])) {
        out.items[i].spread = sd[i];
        has_spread[i] = true;
        dof[i] = group_dof[grp[i]];
      }
  }
  for (size_t i = 0; i < out.items.size(); ++i) {
    Observation& o = out.items[i];
    const double n = o.n, m = o.value;
    // one replicate: no spread to go on, so 10 % of the value stands in
    const double se = has_spread[i] ? o.spread / std::sqrt(n) : 0.1 * std::abs(m);
    o.sigma = std::max({se, resolution_sd(o.observable, m, T[i]) / std::sqrt(n), rel_floor * std::abs(m),
                        abs_floor(o.observable)});
    // a sigma the spread set carries the spread's degrees of freedom; one a floor set is exact
    o.sigma_dof = has_spread[i] && o.sigma == se ? dof[i] : 0.0;
  }
  return out;
}

}  // namespace spreadlab::gap
