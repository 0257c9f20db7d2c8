#include "engine/analysis/profiles.h"

#include <cmath>
#include <cstdio>

#include "engine/analysis/csv.h"
#include "engine/util/errors.h"

namespace spreadlab::analysis {
namespace {
std::string g(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}
nlohmann::json opt(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }
}  // namespace

ProfileAccumulator::ProfileAccumulator(double lo, double width, double stride, int n)
    : lo_(lo), width_(width), stride_(stride), n_(n), sum_(n, 0.0), count_(n, 0.0) {}

void ProfileAccumulator::add(double pos, double ux) {
  const double u = pos - lo_;
  const int hi = static_cast<int>(std::floor(u / stride_));
  const int lo = static_cast<int>(std::floor((u - width_) / stride_));
  for (int i = std::max(0, lo); i <= std::min(n_ - 1, hi); ++i) {
    const double rel = u - i * stride_;
    if (rel >= 0.0 && rel < width_) sum_[i] += ux, count_[i] += 1.0;
  }
}

Profile ProfileAccumulator::profile(const std::string& coordinate) const {
  Profile p;
  p.coordinate = coordinate;
  for (int i = 0; i < n_; ++i) {
    p.pos_over_D.push_back(centre(i));
    p.ux_over_U.push_back(count_[i] > 0 ? sum_[i] / count_[i] : 0.0);
    p.samples.push_back(count_[i]);
  }
  return p;
}

std::string ProfileAccumulator::csv(const std::string& coordinate) const {
  Profile p = profile(coordinate);
  std::string s = coordinate + ",ux_over_U,samples\n";
  for (int i = 0; i < n_; ++i) s += g(p.pos_over_D[i]) + "," + g(p.ux_over_U[i]) + "," + g(p.samples[i]) + "\n";
  return s;
}

ProfileAccumulator before_blade_accumulator() { return ProfileAccumulator(0.0, 1.0, 0.5, 11); }
ProfileAccumulator under_blade_accumulator(double l_from) { return ProfileAccumulator(l_from, 2.0, 2.0, 20); }

Profile parse_profile_csv(std::string_view text, const std::string& name, const std::string& coordinate) {
  CsvTable t = parse_csv(text, name, CsvSpec{{coordinate, "ux_over_U", "samples"}, {}, false});
  Profile p;
  p.name = name;
  p.coordinate = coordinate;
  p.pos_over_D = t.col(coordinate);
  p.ux_over_U = t.col("ux_over_U");
  p.samples = t.col("samples");
  for (size_t i = 0; i < t.rows(); ++i) {
    if (p.samples[i] < 0 || p.samples[i] != std::floor(p.samples[i]))
      throw InputError(t.where(i) + ": column samples: must be a non-negative integer");
    if (i > 0 && !(p.pos_over_D[i] > p.pos_over_D[i - 1]))
      throw InputError(t.where(i) + ": column " + coordinate + ": bins must be in increasing order");
  }
  return p;
}

Profile read_profile_csv(const std::string& path, const std::string& coordinate) {
  return parse_profile_csv(read_text_file(path), path, coordinate);
}

std::optional<double> interpolate(const Profile& p, double x) {
  int prev = -1;
  for (size_t i = 0; i < p.pos_over_D.size(); ++i) {
    if (p.samples[i] <= 0) continue;
    if (std::fabs(p.pos_over_D[i] - x) < 1e-12) return p.ux_over_U[i];
    if (p.pos_over_D[i] > x) {
      if (prev < 0) return std::nullopt;
      const double x0 = p.pos_over_D[prev], x1 = p.pos_over_D[i];
      const double f = (x - x0) / (x1 - x0);
      return p.ux_over_U[prev] + f * (p.ux_over_U[i] - p.ux_over_U[prev]);
    }
    prev = static_cast<int>(i);
  }
  return std::nullopt;
}

BeforeBladeSummary summarize_before(const Profile& p, double gap) {
  BeforeBladeSummary s;
  s.ux_at_gap = interpolate(p, gap);
  double sp = 0, np = 0, sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 0; i < p.pos_over_D.size(); ++i) {
    if (p.samples[i] <= 0) continue;
    const double h = p.pos_over_D[i], u = p.ux_over_U[i];
    if (std::fabs(h - 0.5) < 1e-9) s.ux_at_half_D = u;
    if (h >= gap + 1.0 - 1e-9) sp += u, np += 1;
    if (h <= gap + 1e-9) sw += 1, sx += h, sy += u, sxx += h * h, sxy += h * u;
  }
  if (np > 0) s.plateau = sp / np;
  if (sw >= 2 && sw * sxx - sx * sx > 1e-12) s.band_gradient = (sw * sxy - sx * sy) / (sw * sxx - sx * sx);
  return s;
}

UnderBladeSummary summarize_under(const Profile& p) {
  UnderBladeSummary s;
  for (size_t i = 0; i < p.pos_over_D.size(); ++i) {
    if (p.samples[i] <= 0) continue;
    if (!s.ux_max || p.ux_over_U[i] > *s.ux_max) s.ux_max = p.ux_over_U[i], s.l_at_max = p.pos_over_D[i];
    s.ux_last = p.ux_over_U[i];
  }
  // Slope of the piecewise-linear profile at l = 1: the segment holding it.
  int prev = -1;
  for (size_t i = 0; i < p.pos_over_D.size(); ++i) {
    if (p.samples[i] <= 0) continue;
    if (prev >= 0 && p.pos_over_D[prev] <= 1.0 && p.pos_over_D[i] >= 1.0) {
      s.gradient_at_l1 = (p.ux_over_U[i] - p.ux_over_U[prev]) / (p.pos_over_D[i] - p.pos_over_D[prev]);
      break;
    }
    prev = static_cast<int>(i);
  }
  return s;
}

nlohmann::json profile_json(const Profile& p) {
  return {{"coordinate", p.coordinate}, {"pos_over_D", p.pos_over_D}, {"ux_over_U", p.ux_over_U}, {"samples", p.samples}};
}

nlohmann::json to_json(const BeforeBladeSummary& s) {
  return {{"ux_over_U_at_H_eq_gap", opt(s.ux_at_gap)}, {"ux_over_U_at_H_0p5D", opt(s.ux_at_half_D)},
          {"plateau_ux_over_U", opt(s.plateau)}, {"band_gradient_U_per_D", opt(s.band_gradient)}};
}

nlohmann::json to_json(const UnderBladeSummary& s) {
  return {{"l_over_D_at_max", opt(s.l_at_max)}, {"ux_over_U_max", opt(s.ux_max)},
          {"gradient_at_l_1D_U_per_D", opt(s.gradient_at_l1)}, {"ux_over_U_farthest_bin", opt(s.ux_last)}};
}

}  // namespace spreadlab::analysis
