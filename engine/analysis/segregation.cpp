#include "engine/analysis/segregation.h"

#include <cmath>
#include <cstdio>
#include <numbers>

namespace spreadlab::analysis {
namespace {
std::string g(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}
}  // namespace

Composition composition(const Layer& l, const std::string& label, double width, double x_from, double x_to) {
  Composition c;
  c.label = label;
  c.class_basis = l.has_class() ? "class" : "d_v_bins_um";
  double dsum = 0;
  for (size_t i = 0; i < l.size(); ++i) {
    if (l.x[i] < x_from || l.x[i] > x_to) continue;
    const double dv = l.has_d_v() ? l.d_v[i] : std::cbrt(6.0 * l.volume[i] / std::numbers::pi);
    const double key = l.has_class() ? l.cls[i] : std::floor(dv / width) * width * 1e6;
    auto& s = c.classes[key];
    s.n += 1;
    s.volume += l.volume[i];
    c.n_total += 1;
    c.volume_total += l.volume[i];
    dsum += dv * l.volume[i];
  }
  for (auto& [k, s] : c.classes) {
    s.number_fraction = s.n / c.n_total;
    s.volume_fraction = s.volume / c.volume_total;
  }
  c.mean_d_v = c.volume_total > 0 ? dsum / c.volume_total : 0.0;
  return c;
}

nlohmann::json segregation_json(const std::vector<Composition>& parts) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& c : parts) {
    nlohmann::json cl = nlohmann::json::object();
    for (const auto& [k, s] : c.classes)
      cl[g(k)] = {{"n", s.n}, {"volume_m3", s.volume}, {"number_fraction", s.number_fraction},
                  {"volume_fraction", s.volume_fraction}};
    j[c.label] = {{"class_basis", c.class_basis}, {"n", c.n_total}, {"volume_m3", c.volume_total},
                  {"mean_d_v_m", c.mean_d_v}, {"classes", cl}};
  }
  // Enrichment: layer and final heap against the initial heap (or the heap when no initial).
  const Composition* ref = nullptr;
  for (const auto& c : parts) if (c.label == "heap_initial") ref = &c;
  if (!ref) for (const auto& c : parts) if (c.label == "heap") ref = &c;
  if (ref) {
    for (const auto& c : parts) {
      if (&c == ref) continue;
      nlohmann::json r = nlohmann::json::object();
      for (const auto& [k, s] : ref->classes) {
        auto it = c.classes.find(k);
        const double f = it == c.classes.end() ? 0.0 : it->second.volume_fraction;
        r[g(k)] = s.volume_fraction > 0 ? f / s.volume_fraction : 0.0;
      }
      j["volume_fraction_ratio_" + c.label + "_over_" + ref->label] = r;
    }
  }
  return j;
}

std::string segregation_csv(const std::vector<Composition>& parts) {
  std::string s = "set,class,n,volume,number_fraction,volume_fraction\n";
  for (const auto& c : parts)
    for (const auto& [k, v] : c.classes)
      s += c.label + "," + g(k) + "," + g(v.n) + "," + g(v.volume) + "," + g(v.number_fraction) + "," +
           g(v.volume_fraction) + "\n";
  return s;
}

}  // namespace spreadlab::analysis
