// The statistics of the diagnosis, on plain vectors (tested on synthetic responses):
// z-scores, chi^2, an effect's response interpolated between simulated strengths, the strength
// fit (minimum chi^2, interval from delta chi^2 = 1), BIC weights and signature correlation.
#pragma once
#include <string>
#include <vector>

namespace spreadlab::gap {

// z = (real - sim) / sqrt(sigma_real^2 + sigma_sim^2).
double z_score(double real, double sigma_real, double sim, double sigma_sim);

// The misfit of one point: z^2, or with huber_k > 0 Huber's loss (z^2 for |z| <= k, then
// 2k|z| - k^2, linear). DEM observables have heavy tails (an intermittent burst moves a
// velocity-profile point of one seed 5-10 sigma); with z^2 one such point outweighs a pattern
// over thirty points and the fit chases it.
double misfit(double z, double huber_k);

// The response of one effect: at strengths s[k] (ascending), the simulated mean m[k][i] and
// its standard error e[k][i] on every observation i. Interpolated piecewise-linearly in s (or
// in log s), constant beyond the ends.
struct Response {
  std::vector<double> strengths;
  std::vector<std::vector<double>> mean, err;  // [k][i]
  bool log_scale = false;
  bool discrete = false;
  void at(double s, std::vector<double>& m, std::vector<double>& e) const;
};

struct Fit {
  double strength = 0, lo = 0, hi = 0;  // best, and the delta chi^2 = 1 interval
  double chi2 = 0;                      // at the best strength (calibration points)
  bool at_edge = false;                 // the best strength is at an end of the simulated range
  std::vector<double> scan_s, scan_chi2;  // the chi^2 profile
};

// chi^2 of `real` (with sigma) against the response at s, over the points where use[i].
double chi2_at(const Response& r, double s, const std::vector<double>& real, const std::vector<double>& sigma,
               const std::vector<bool>& use, double huber_k = 0);
// Minimises chi^2 over [strengths.front(), strengths.back()] (a scan of n points then a golden
// section refinement; discrete: the grid points only).
// With huber_k > 0 the misfit is Huber's (see misfit) and `chi2` holds its sum.
Fit fit_strength(const Response& r, const std::vector<double>& real, const std::vector<double>& sigma,
                 const std::vector<bool>& use, int n_scan = 241, double huber_k = 0);

// BIC = chi^2 + k ln n.
double bic(double chi2, int k_params, int n_points);
// exp(-(BIC_j - min BIC)/2), normalised to sum 1.
std::vector<double> bic_weights(const std::vector<double>& bics);
// Pearson correlation of two vectors (0 when either is constant).
double correlation(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace spreadlab::gap

namespace spreadlab::gap {
// Uncentred correlation (cosine of the angle) of two signatures; 0 when either is zero.
double cosine_similarity(const std::vector<double>& a, const std::vector<double>& b);
}  // namespace spreadlab::gap

namespace spreadlab::gap {
// Pooled standard deviation: items with the same group (an observable at one profile point,
// over the conditions) share sqrt(mean of their variances); NaN items are left out of the mean
// and get the pool. With B seeds at C conditions the pool has C (B - 1) degrees of freedom
// instead of B - 1: the spread of 3 seeds at one gap alone can be 10x off (found: a layer solid
// fraction sd of 0.002 at 2.0 D against 0.037 at 1.5 D, which made withheld z of -20).
std::vector<double> pooled_sd(const std::vector<std::string>& group, const std::vector<double>& sd);
}  // namespace spreadlab::gap
