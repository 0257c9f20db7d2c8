// The statistics of the diagnosis, on plain vectors (tested on synthetic responses):
// z-scores, chi^2, an effect's response interpolated between simulated strengths, the strength
// fit (minimum chi^2, interval from delta chi^2 = 1), BIC weights and signature correlation.
#pragma once
#include <limits>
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

// Student's t misfit: -2 ln of its density up to a constant, (nu + 1) ln(1 + z^2 / nu), z^2 for
// nu = inf (or <= 0: no spread estimated). Why: a sigma estimated from a spread with nu degrees
// of freedom is itself uncertain, and z is then t-distributed, not normal; with 2 repeats at each
// of 3 gaps (nu = 3) a pair that happens to agree can make sigma 4x small, and z^2 lets that one
// point decide the attribution (the worked case, session 18). Quadratic near 0 like z^2 ((nu+1)/nu
// z^2), logarithmic in the tails.
double student_t_misfit(double z, double nu);

// Welch-Satterthwaite's degrees of freedom of sigma_1^2 + sigma_2^2 whose parts have nu_1 and
// nu_2 (inf or <= 0: known exactly); inf where both are exact.
double welch_dof(double sigma1, double nu1, double sigma2, double nu2);

// How the attribution scores one point. Default: z^2 (chi^2). huber_k > 0: Huber's loss.
// dof_real non-empty: Student's t with the Welch-Satterthwaite degrees of freedom of the point's
// combined sigma, from dof_real[i] (behind the real sigma; inf or <= 0: exact) and dof_sim[i]
// (behind the simulated one; empty: exact). Huber and Student's t do not combine (t wins).
struct Misfit {
  double huber_k = 0;
  std::vector<double> dof_real, dof_sim;
  static Misfit huber(double k) {
    Misfit m;
    m.huber_k = k;
    return m;
  }
  bool student_t() const { return !dof_real.empty(); }
  // the score of point i whose z came from sigma_real and sigma_sim
  double operator()(size_t i, double z, double sigma_real, double sigma_sim) const;
};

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
               const std::vector<bool>& use, const Misfit& misfit = {});
// Minimises chi^2 over [strengths.front(), strengths.back()] (a scan of n points then a golden
// section refinement; discrete: the grid points only).
// With a Misfit other than chi^2 (Huber's, Student's t) `chi2` holds its sum.
Fit fit_strength(const Response& r, const std::vector<double>& real, const std::vector<double>& sigma,
                 const std::vector<bool>& use, int n_scan = 241, const Misfit& misfit = {});

// BIC = chi^2 + k ln n.
double bic(double chi2, int k_params, int n_points);

// P(chi^2 with k degrees of freedom >= chi2): how often noise alone gives a misfit this large
// (Wilson-Hilferty's cube-root normal approximation: within 0.003 of the exact tail for k >= 10,
// 0.01 for k >= 3). 1 for chi2 <= 0 or k <= 0.
double chi2_p_value(double chi2, int k);

// The verdict on one shrink (chi^2 before -> after over n points of the withheld data, given the
// calibration shrink fraction). A gap is "beyond noise" where noise alone gives a chi^2 this
// large with p <= 0.05 (chi2_p_value). Where the withheld data show no gap beyond their noise,
// no fit can shrink them: (before - after) / before is then noise over noise (with n = 14
// points chi^2 scatters by sqrt(2 n) = 5.3 around n), so the fraction says nothing about the
// fit and is not scored; such a fit over-fits only if it opens a gap the data do not show
// (after beyond noise, and above before). Where the withheld gap is beyond noise, a fit
// over-fits when the calibration gap shrinks by >= 30 % but the withheld one by less than half
// as much (the rule of gap-diagnosis.md, unchanged).
struct ShrinkVerdict {
  double p_before = 1, p_after = 1;
  bool gap_beyond_noise = false;  // the withheld chi^2 before, p <= 0.05
  bool over_fitting = false;
};
ShrinkVerdict judge_withheld_shrink(double calibration_fraction, double chi2_before, double chi2_after, int n);

// Detection limits. Data made with an effect at strength s differ from the baseline model by
// d_i = m_i(s) - m0_i; in units of sigma_i = sqrt(sigma_real_i^2 + e0_i^2) the signal is
// S = sum d_i^2. Blaming the effect needs its BIC to beat the baseline's: a chi^2 drop of
// S + 2 sum d_i eps_i > ln n (eps: unit noise), whose spread is 2 sqrt(S). With power P (z_P
// its normal quantile) that holds when sqrt(S) >= (2 z_P + sqrt(4 z_P^2 + 4 ln n)) / 2, i.e.
// S >= detectable_signal2(n, P). Below it no diagnosis of these data can name the effect;
// above it, it can (the ranking among effects and the confirmation still decide whether it is).
double detectable_signal2(int n_points, double power = 0.8);

// S at strength s from a simulated response, its simulation noise taken out: the sum over `use`
// of ((m(s) - m0)^2 - e(s)^2 - e0^2) / sigma^2, not below 0.
double expected_signal2(const Response& r, double s, const std::vector<double>& m0, const std::vector<double>& e0,
                        const std::vector<double>& sigma_real, const std::vector<bool>& use);

// The strengths nearest to the baseline, below and above it, whose signal reaches signal2
// (scanned over the simulated range; NaN where it is not reached within it).
struct DetectionLimits {
  double below = std::numeric_limits<double>::quiet_NaN(), above = std::numeric_limits<double>::quiet_NaN();
};
DetectionLimits detection_limits(const Response& r, double baseline, const std::vector<double>& m0,
                                 const std::vector<double>& e0, const std::vector<double>& sigma_real,
                                 const std::vector<bool>& use, double signal2, int n_scan = 241);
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

// A variance per condition shrunk toward its group's pool: each item i (one observable at one
// condition) has a sum of squared deviations ss[i] over dof[i] degrees of freedom; its group
// (the observable over the conditions) pools V = sum ss / sum dof, and the item gets
//   var[i] = (ss[i] + k V) / (dof[i] + k),   dof_eff[i] = min(dof[i] + k, sum dof)
// (the pool as a prior worth k degrees of freedom: a scaled-inverse-chi^2 prior's posterior
// mean). k = 0: each condition's own (the pool where it has none); k = inf: the pool. Why: the
// scatter follows the gap (the layer height's sd at 1.5 D is 2.7x its sd at 2.5 D on the fast
// tier), so one pooled sd over-weights the narrow gap; but a condition with 2 degrees of
// freedom alone (a withheld gap's baseline) can be 10x off, and the prior keeps it near the pool.
struct ShrunkVariance {
  std::vector<double> var, dof;
};
ShrunkVariance shrunk_variance(const std::vector<std::string>& group, const std::vector<double>& ss,
                               const std::vector<double>& dof, double k);
}  // namespace spreadlab::gap
