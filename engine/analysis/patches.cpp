#include "engine/analysis/patches.h"

#include <cmath>
#include <cstdio>

#include "engine/util/errors.h"

namespace spreadlab::analysis {
namespace {
constexpr double kEps = 1e-9;

std::string g(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}
}  // namespace

std::string length_key(double len) {
  char b[64];
  if (std::fabs(len * 10.0 - std::round(len * 10.0)) < 1e-9) std::snprintf(b, sizeof b, "%.1f", len);
  else std::snprintf(b, sizeof b, "%g", len);
  return b;
}

PatchResult analyse_patches(const Layer& layer, const PatchParams& p) {
  if (!(p.D > 0.0)) throw InputError("--D: must be > 0 (m), got " + g(p.D));
  if (!(p.width_over_D > 0.0)) throw InputError("--width-over-D: must be > 0");
  if (!(p.gap_over_D > p.critical_gap_over_D))
    throw InputError("--gap-over-D " + g(p.gap_over_D) + ": must be above the critical gap " +
                     g(p.critical_gap_over_D) + " (Eq. 5 divides by delta - delta_c)");
  if (!(p.dx_over_D > 0.0) || !(p.stride_x_over_D > 0.0) || !(p.dy_over_D > 0.0))
    throw InputError("patch bins: dx, stride and dy must be > 0");
  if (p.spread_time_s && !(*p.spread_time_s > 0.0))
    throw InputError("--spread-time: must be > 0 (s)");

  PatchResult r;
  r.params = p;
  const double D = p.D, W = p.width_over_D;
  // Window.
  if (p.x_from_over_D) r.x_from_over_D = *p.x_from_over_D;
  if (p.x_to_over_D) r.x_to_over_D = *p.x_to_over_D;
  if (!p.x_from_over_D || !p.x_to_over_D) {
    if (layer.size() == 0)
      throw InputError(layer.name + ": empty layer and no window given (--x-from-over-D/--x-to-over-D)");
    double lo = layer.x[0], hi = layer.x[0];
    for (double x : layer.x) lo = std::min(lo, x), hi = std::max(hi, x);
    if (!p.x_from_over_D) r.x_from_over_D = lo / D;
    if (!p.x_to_over_D) r.x_to_over_D = hi / D;
  }
  const double L = r.x_to_over_D - r.x_from_over_D;
  r.nx = static_cast<int>(std::floor((L - p.dx_over_D) / p.stride_x_over_D + kEps)) + 1;
  if (L < p.dx_over_D - kEps || r.nx < 1)
    throw InputError("patch window x/D [" + g(r.x_from_over_D) + ", " + g(r.x_to_over_D) +
                     "] is shorter than one bin (" + g(p.dx_over_D) + " D)");
  r.ny = std::max(1, static_cast<int>(std::lround(W / (p.dy_over_D / 2.0))));
  r.stride_y_over_D = W / r.ny;
  r.spread_time_s = p.spread_time_s ? *p.spread_time_s : L * D / p.spread_speed;

  const size_t nbins = static_cast<size_t>(r.nx) * r.ny;
  r.bin_volume.assign(nbins, 0.0);
  double z_sum = 0.0;
  for (size_t i = 0; i < layer.size(); ++i) {
    const double u = layer.x[i] / D - r.x_from_over_D;  // x/D from the window start
    if (u < 0.0 || u > L) continue;  // window ends inclusive
    r.deposited_volume_m3 += layer.volume[i];
    ++r.clumps_in_window;
    z_sum += layer.z[i];
    double yw = std::fmod(layer.y[i] / D, W);
    if (yw < 0.0) yw += W;
    const int k_hi = static_cast<int>(std::floor(u / p.stride_x_over_D));
    const int k_lo = static_cast<int>(std::floor((u - p.dx_over_D) / p.stride_x_over_D));
    for (int k = std::max(0, k_lo); k <= std::min(r.nx - 1, k_hi); ++k) {
      const double rel = u - k * p.stride_x_over_D;
      if (rel < 0.0 || rel >= p.dx_over_D) continue;
      for (int j = 0; j < r.ny; ++j) {
        double ry = std::fmod(yw - j * r.stride_y_over_D, W);
        if (ry < 0.0) ry += W;
        if (ry < p.dy_over_D) r.bin_volume[static_cast<size_t>(k) * r.ny + j] += layer.volume[i];
      }
    }
  }

  r.mean_height_over_D = r.clumps_in_window > 0 ? z_sum / r.clumps_in_window / D : std::nan("");
  const double bin_area = p.dx_over_D * D * p.dy_over_D * D;
  const double crit_denom = bin_area * (p.gap_over_D - p.critical_gap_over_D) * D;
  const double solid_denom = bin_area * p.gap_over_D * D;
  r.empty.assign(nbins, 0);
  size_t n_empty = 0;
  double sf_sum = 0.0, sf_sq = 0.0;
  for (size_t b = 0; b < nbins; ++b) {
    if (r.bin_volume[b] / crit_denom < p.empty_threshold) r.empty[b] = 1, ++n_empty;
    const double sf = r.bin_volume[b] / solid_denom;
    sf_sum += sf;
    sf_sq += sf * sf;
  }
  r.coverage = 1.0 - static_cast<double>(n_empty) / nbins;
  r.solid_fraction_mean = sf_sum / nbins;
  r.solid_fraction_std = std::sqrt(std::max(0.0, sf_sq / nbins - r.solid_fraction_mean * r.solid_fraction_mean));

  std::vector<char> legend(r.nx, 0);
  for (int k = 0; k < r.nx; ++k)
    for (int j = 0; j < r.ny; ++j)
      if (r.is_empty(k, j)) legend[k] = 1;
  for (int k = 0; k < r.nx; ++k)
    if (legend[k]) {
      r.legend_bins.push_back(k);
      r.legends_x_over_D.push_back(r.bin_x_start_over_D(k));
    }
  for (int k = 0; k < r.nx;) {
    if (!legend[k]) { ++k; continue; }
    int e = k;
    while (e + 1 < r.nx && legend[e + 1]) ++e;
    Patch pt;
    pt.first_bin = k;
    pt.legends = e - k + 1;
    pt.x_start_over_D = r.bin_x_start_over_D(k);
    pt.length_over_D = p.dx_over_D + (pt.legends - 1) * p.stride_x_over_D;
    pt.touches_window_end = (k == 0 || e == r.nx - 1);
    r.patches.push_back(pt);
    k = e + 1;
  }
  double sum = 0.0;
  for (const auto& pt : r.patches) {
    r.longest_over_D = std::max(r.longest_over_D, pt.length_over_D);
    sum += pt.length_over_D;
    ++r.count_by_length[pt.length_over_D];
  }
  if (!r.patches.empty()) r.mean_length_over_D = sum / r.patches.size();
  return r;
}

nlohmann::json patches_json(const PatchResult& r) {
  using nlohmann::json;
  const auto& p = r.params;
  json j;
  j["D"] = p.D;
  j["gap_over_D"] = p.gap_over_D;
  j["critical_gap_over_D"] = p.critical_gap_over_D;
  j["width_over_D"] = p.width_over_D;
  j["bins"] = {{"dx_over_D", p.dx_over_D}, {"dy_over_D", p.dy_over_D}, {"nx", r.nx}, {"ny", r.ny},
               {"stride_x_over_D", p.stride_x_over_D}, {"stride_y_over_D", r.stride_y_over_D},
               {"empty_threshold", p.empty_threshold}};
  j["window"] = {{"x_from_over_D", r.x_from_over_D}, {"x_to_over_D", r.x_to_over_D}};
  j["spread_time_s"] = r.spread_time_s;
  j["legends_x_over_D"] = r.legends_x_over_D;
  json arr = json::array();
  for (const auto& pt : r.patches)
    arr.push_back({{"x_start_over_D", pt.x_start_over_D}, {"legends", pt.legends},
                   {"length_over_D", pt.length_over_D}, {"touches_window_end", pt.touches_window_end}});
  j["patches"] = arr;
  j["n_patches"] = r.patches.size();
  j["longest_over_D"] = r.longest_over_D;
  j["mean_length_over_D"] = r.mean_length_over_D;
  json freq = json::object(), prob = json::object();
  for (const auto& [len, n] : r.count_by_length) {
    freq[length_key(len)] = n / r.spread_time_s;
    prob[length_key(len)] = static_cast<double>(n) / r.patches.size();
  }
  j["frequency_hz_by_length"] = freq;
  j["probability_by_length"] = prob;
  j["coverage"] = r.coverage;
  j["solid_fraction_mean"] = r.solid_fraction_mean;
  j["solid_fraction_std"] = r.solid_fraction_std;
  j["deposited_volume_m3"] = r.deposited_volume_m3;
  j["clumps_in_window"] = r.clumps_in_window;
  if (std::isfinite(r.mean_height_over_D)) j["mean_height_over_D"] = r.mean_height_over_D;
  return j;
}

std::string patches_csv(const PatchResult& r) {
  std::string s = "x_start_over_D,legends,length_over_D,touches_window_end\n";
  for (const auto& pt : r.patches)
    s += g(pt.x_start_over_D) + "," + std::to_string(pt.legends) + "," + g(pt.length_over_D) + "," +
         (pt.touches_window_end ? "1" : "0") + "\n";
  return s;
}

std::string patch_lengths_csv(const PatchResult& r) {
  std::string s = "length_over_D,count,frequency_hz,probability\n";
  for (const auto& [len, n] : r.count_by_length)
    s += g(len) + "," + std::to_string(n) + "," + g(n / r.spread_time_s) + "," +
         g(static_cast<double>(n) / r.patches.size()) + "\n";
  return s;
}

}  // namespace spreadlab::analysis
