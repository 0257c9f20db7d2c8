#include "engine/gap/stats.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace spreadlab::gap {

double z_score(double real, double sigma_real, double sim, double sigma_sim) {
  const double s = std::sqrt(sigma_real * sigma_real + sigma_sim * sigma_sim);
  return s > 0 ? (real - sim) / s : 0.0;
}

double misfit(double z, double k) {
  const double a = std::abs(z);
  return k > 0 && a > k ? 2 * k * a - k * k : z * z;
}

double student_t_misfit(double z, double nu) {
  if (!(nu > 0) || std::isinf(nu)) return z * z;
  return (nu + 1) * std::log1p(z * z / nu);
}

double welch_dof(double s1, double nu1, double s2, double nu2) {
  const double a = s1 * s1, b = s2 * s2;
  const double ta = nu1 > 0 && std::isfinite(nu1) ? a * a / nu1 : 0.0;
  const double tb = nu2 > 0 && std::isfinite(nu2) ? b * b / nu2 : 0.0;
  return ta + tb > 0 ? (a + b) * (a + b) / (ta + tb) : std::numeric_limits<double>::infinity();
}

double Misfit::operator()(size_t i, double z, double sigma_real, double sigma_sim) const {
  if (!student_t()) return misfit(z, huber_k);
  const double nr = i < dof_real.size() ? dof_real[i] : 0.0, ns = i < dof_sim.size() ? dof_sim[i] : 0.0;
  return student_t_misfit(z, welch_dof(sigma_real, nr, sigma_sim, ns));
}

void Response::at(double s, std::vector<double>& m, std::vector<double>& e) const {
  const size_t n = mean.empty() ? 0 : mean[0].size();
  m.assign(n, 0.0);
  e.assign(n, 0.0);
  if (strengths.empty()) return;
  auto u = [&](double v) { return log_scale ? std::log(std::max(v, 1e-300)) : v; };
  size_t k = 0;
  double f = 0;
  if (s <= strengths.front()) {
    k = 0;
    f = 0;
  } else if (s >= strengths.back()) {
    k = strengths.size() - 1;
    f = 0;
  } else {
    while (k + 1 < strengths.size() && strengths[k + 1] < s) ++k;
    const double a = u(strengths[k]), b = u(strengths[k + 1]);
    f = b > a ? (u(s) - a) / (b - a) : 0;
    if (discrete) f = f < 0.5 ? 0 : 1;
  }
  for (size_t i = 0; i < n; ++i) {
    if (f == 0 || k + 1 >= strengths.size()) {
      m[i] = mean[k][i];
      e[i] = err[k][i];
    } else {
      m[i] = (1 - f) * mean[k][i] + f * mean[k + 1][i];
      e[i] = std::sqrt((1 - f) * err[k][i] * err[k][i] + f * err[k + 1][i] * err[k + 1][i]);
    }
  }
}

double chi2_at(const Response& r, double s, const std::vector<double>& real, const std::vector<double>& sigma,
               const std::vector<bool>& use, const Misfit& misfit) {
  std::vector<double> m, e;
  r.at(s, m, e);
  double c = 0;
  for (size_t i = 0; i < real.size() && i < m.size(); ++i)
    if (use[i]) {
      c += misfit(i, z_score(real[i], sigma[i], m[i], e[i]), sigma[i], e[i]);
    }
  return c;
}

Fit fit_strength(const Response& r, const std::vector<double>& real, const std::vector<double>& sigma,
                 const std::vector<bool>& use, int n_scan, const Misfit& misfit) {
  Fit f;
  if (r.strengths.empty()) return f;
  const double a = r.strengths.front(), b = r.strengths.back();
  auto to_s = [&](double u) { return r.log_scale ? std::exp(u) : u; };
  const double ua = r.log_scale ? std::log(a) : a, ub = r.log_scale ? std::log(b) : b;
  if (r.discrete || r.strengths.size() == 1 || ub <= ua) {
    f.scan_s = r.strengths;
  } else {
    for (int k = 0; k < n_scan; ++k) f.scan_s.push_back(to_s(ua + (ub - ua) * k / (n_scan - 1)));
  }
  for (double s : f.scan_s) f.scan_chi2.push_back(chi2_at(r, s, real, sigma, use, misfit));
  size_t best = static_cast<size_t>(std::min_element(f.scan_chi2.begin(), f.scan_chi2.end()) - f.scan_chi2.begin());
  f.strength = f.scan_s[best];
  f.chi2 = f.scan_chi2[best];
  if (!r.discrete && f.scan_s.size() > 2) {  // golden section between the neighbours
    auto uof = [&](double s) { return r.log_scale ? std::log(s) : s; };
    double lo = uof(f.scan_s[best > 0 ? best - 1 : 0]), hi = uof(f.scan_s[std::min(best + 1, f.scan_s.size() - 1)]);
    const double g = 0.5 * (std::sqrt(5.0) - 1);
    double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    double f1 = chi2_at(r, to_s(x1), real, sigma, use, misfit), f2 = chi2_at(r, to_s(x2), real, sigma, use, misfit);
    for (int it = 0; it < 60; ++it) {
      if (f1 < f2) {
        hi = x2; x2 = x1; f2 = f1; x1 = hi - g * (hi - lo); f1 = chi2_at(r, to_s(x1), real, sigma, use, misfit);
      } else {
        lo = x1; x1 = x2; f1 = f2; x2 = lo + g * (hi - lo); f2 = chi2_at(r, to_s(x2), real, sigma, use, misfit);
      }
    }
    const double u = 0.5 * (lo + hi), c = chi2_at(r, to_s(u), real, sigma, use, misfit);
    if (c < f.chi2) {
      f.chi2 = c;
      f.strength = to_s(u);
    }
  }
  // interval: where chi^2 <= min + 1, walking out from the best scan point
  const double lim = f.chi2 + 1.0;
  size_t i = best, j = best;
  while (i > 0 && f.scan_chi2[i - 1] <= lim) --i;
  while (j + 1 < f.scan_s.size() && f.scan_chi2[j + 1] <= lim) ++j;
  auto cross = [&](size_t in, size_t out) {  // linear interpolation of the crossing
    const double c0 = f.scan_chi2[in], c1 = f.scan_chi2[out];
    const double t = c1 != c0 ? std::clamp((lim - c0) / (c1 - c0), 0.0, 1.0) : 0.0;
    return f.scan_s[in] + t * (f.scan_s[out] - f.scan_s[in]);
  };
  f.lo = (i > 0 && !r.discrete) ? cross(i, i - 1) : f.scan_s[i];
  f.hi = (j + 1 < f.scan_s.size() && !r.discrete) ? cross(j, j + 1) : f.scan_s[j];
  f.lo = std::min(f.lo, f.strength);
  f.hi = std::max(f.hi, f.strength);
  const double span = r.log_scale ? std::log(b / a) : b - a;
  const double d0 = r.log_scale ? std::log(f.strength / a) : f.strength - a;
  const double d1 = r.log_scale ? std::log(b / f.strength) : b - f.strength;
  f.at_edge = !r.discrete && span > 0 && (d0 < 1e-3 * span || d1 < 1e-3 * span);
  return f;
}

double bic(double chi2, int k, int n) { return chi2 + k * std::log(std::max(n, 1)); }

double chi2_p_value(double chi2, int k) {
  if (k <= 0 || !(chi2 > 0)) return 1.0;
  const double a = 2.0 / (9.0 * k);
  const double z = (std::cbrt(chi2 / k) - (1.0 - a)) / std::sqrt(a);
  return 0.5 * std::erfc(z / std::sqrt(2.0));
}

ShrinkVerdict judge_withheld_shrink(double fc, double before, double after, int n) {
  ShrinkVerdict v;
  v.p_before = chi2_p_value(before, n);
  v.p_after = chi2_p_value(after, n);
  v.gap_beyond_noise = n > 0 && v.p_before <= 0.05;
  if (v.gap_beyond_noise) {
    const double fw = before > 0 ? 1.0 - after / before : 0.0;
    v.over_fitting = fc >= 0.3 && fw < 0.5 * fc;
  } else {
    v.over_fitting = n > 0 && v.p_after <= 0.05 && after > before;
  }
  return v;
}

double detectable_signal2(int n, double power) {
  // the normal quantile of `power` by bisection of Phi(x) = 0.5 erfc(-x / sqrt 2)
  double lo = -10, hi = 10;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < power ? lo : hi) = mid;
  }
  const double zp = 0.5 * (lo + hi), ln_n = std::log(std::max(n, 1));
  const double root = zp + std::sqrt(zp * zp + ln_n);  // the positive root of S - 2 zp sqrt(S) - ln n = 0 in sqrt(S)
  return root > 0 ? root * root : 0.0;
}

double expected_signal2(const Response& r, double s, const std::vector<double>& m0, const std::vector<double>& e0,
                        const std::vector<double>& sigma_real, const std::vector<bool>& use) {
  std::vector<double> m, e;
  r.at(s, m, e);
  double sum = 0;
  for (size_t i = 0; i < m.size() && i < use.size(); ++i) {
    if (!use[i]) continue;
    const double v = sigma_real[i] * sigma_real[i] + e0[i] * e0[i];
    if (!(v > 0) || !std::isfinite(m[i]) || !std::isfinite(m0[i])) continue;
    const double d = m[i] - m0[i];
    sum += (d * d - e[i] * e[i] - e0[i] * e0[i]) / v;
  }
  return std::max(0.0, sum);
}

DetectionLimits detection_limits(const Response& r, double baseline, const std::vector<double>& m0,
                                 const std::vector<double>& e0, const std::vector<double>& sigma_real,
                                 const std::vector<bool>& use, double signal2, int n_scan) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  DetectionLimits d;  // NaN: not reached
  if (r.strengths.empty()) return d;
  auto u = [&](double v) { return r.log_scale ? std::log(std::max(v, 1e-300)) : v; };
  auto inv = [&](double v) { return r.log_scale ? std::exp(v) : v; };
  // from the baseline outwards to one end: the first strength whose signal reaches signal2
  auto scan = [&](double end) {
    std::vector<double> pts;
    if (r.discrete) {
      for (double s : r.strengths)
        if ((end > baseline && s > baseline) || (end < baseline && s < baseline)) pts.push_back(s);
      if (end < baseline) std::reverse(pts.begin(), pts.end());
    } else {
      const int n = std::max(n_scan / 2, 2);
      for (int k = 1; k <= n; ++k) pts.push_back(inv(u(baseline) + (u(end) - u(baseline)) * k / n));
    }
    for (double s : pts)
      if (expected_signal2(r, s, m0, e0, sigma_real, use) >= signal2) return s;
    return nan;
  };
  if (r.strengths.back() > baseline) d.above = scan(r.strengths.back());
  if (r.strengths.front() < baseline) d.below = scan(r.strengths.front());
  return d;
}

std::vector<double> bic_weights(const std::vector<double>& b) {
  std::vector<double> w(b.size(), 0.0);
  if (b.empty()) return w;
  const double m = *std::min_element(b.begin(), b.end());
  double s = 0;
  for (size_t i = 0; i < b.size(); ++i) s += w[i] = std::exp(-0.5 * (b[i] - m));
  for (double& x : w) x /= s;
  return w;
}

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const size_t n = std::min(a.size(), b.size());
  if (n < 2) return 0;
  double ma = 0, mb = 0;
  for (size_t i = 0; i < n; ++i) ma += a[i], mb += b[i];
  ma /= n;
  mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < n; ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  if (saa <= 0 || sbb <= 0) return 0;
  return sab / std::sqrt(saa * sbb);
}

}  // namespace spreadlab::gap

namespace spreadlab::gap {
double cosine_similarity(const std::vector<double>& a, const std::vector<double>& b) {
  double ab = 0, aa = 0, bb = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    ab += a[i] * b[i];
    aa += a[i] * a[i];
    bb += b[i] * b[i];
  }
  return aa > 0 && bb > 0 ? ab / std::sqrt(aa * bb) : 0.0;
}

std::vector<double> pooled_sd(const std::vector<std::string>& group, const std::vector<double>& sd) {
  std::map<std::string, std::pair<double, int>> var;
  for (size_t i = 0; i < sd.size(); ++i)
    if (std::isfinite(sd[i])) {
      var[group[i]].first += sd[i] * sd[i];
      var[group[i]].second++;
    }
  std::vector<double> out(sd.size(), std::nan(""));
  for (size_t i = 0; i < sd.size(); ++i)
    if (auto it = var.find(group[i]); it != var.end()) out[i] = std::sqrt(it->second.first / it->second.second);
  return out;
}

ShrunkVariance shrunk_variance(const std::vector<std::string>& group, const std::vector<double>& ss,
                               const std::vector<double>& dof, double k) {
  std::map<std::string, std::pair<double, double>> pool;  // group -> (sum ss, sum dof)
  for (size_t i = 0; i < ss.size(); ++i) {
    auto& p = pool[group[i]];
    p.first += ss[i];
    p.second += dof[i];
  }
  ShrunkVariance out{std::vector<double>(ss.size(), 0.0), std::vector<double>(ss.size(), 0.0)};
  for (size_t i = 0; i < ss.size(); ++i) {
    const auto& [S, D] = pool[group[i]];
    if (D <= 0) continue;  // nothing replicated in the group: no variance
    const double V = S / D;
    if (std::isinf(k) || dof[i] <= 0) {
      out.var[i] = V;
      out.dof[i] = D;
    } else {
      out.var[i] = (ss[i] + k * V) / (dof[i] + k);
      out.dof[i] = std::min(dof[i] + k, D);
    }
  }
  return out;
}
}  // namespace spreadlab::gap
