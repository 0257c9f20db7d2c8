#include "engine/analysis/figures.h"

#include <algorithm>
#include <cstdio>

namespace spreadlab::analysis {
namespace {
std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}
}  // namespace

std::string gap_label(double g) {
  char b[64];
  std::snprintf(b, sizeof b, "δ/D = %g", g);
  return b;
}

PlotSpec fig09_before_blade(const std::vector<ProfileCurve>& curves) {
  PlotSpec s;
  s.title = "Fig. 9: u_x before the blade";
  s.xlabel = "H / D";
  s.ylabel = "u_x / U";
  for (const auto& c : curves) {
    PlotSeries ps{gap_label(c.gap_over_D), {}, {}, "linespoints pt 7"};
    for (size_t i = 0; i < c.profile.pos_over_D.size(); ++i)
      if (c.profile.samples[i] > 0) ps.x.push_back(c.profile.pos_over_D[i]), ps.y.push_back(c.profile.ux_over_U[i]);
    s.series.push_back(ps);
  }
  return s;
}

PlotSpec fig10_under_blade(const std::vector<ProfileCurve>& curves) {
  PlotSpec s = fig09_before_blade(curves);
  s.title = "Fig. 10: u_x under the blade (l from the front tip)";
  s.xlabel = "l / D";
  s.extra.push_back("set arrow from 0, graph 0 to 0, graph 1 nohead dt 3 lc rgb 'gray40'");
  return s;
}

PlotSpec fig12_deposit(const std::vector<double>& gap, const std::vector<double>& vol,
                       const std::optional<DepositFit>& fit) {
  PlotSpec s;
  s.title = "Fig. 12: deposited volume against the gap";
  s.xlabel = "δ / D";
  s.ylabel = "V_{pt} (m^3)";
  s.series.push_back({"runs", gap, vol, "points pt 7 ps 1.5"});
  if (fit) {
    char t[160];
    std::snprintf(t, sizeof t, "fit V = %.4g (δ/D - %.3f), R^2 = %.4f", fit->a, fit->delta_c_over_D, fit->r2);
    s.functions.push_back({t, num(fit->a) + "*(x-(" + num(fit->delta_c_over_D) + "))"});
    double lo = fit->delta_c_over_D, hi = fit->delta_c_over_D;
    for (double g : gap) lo = std::min(lo, g), hi = std::max(hi, g);
    s.xrange = std::make_pair(std::min(0.0, lo - 0.25), hi + 0.25);
  }
  return s;
}

PlotSpec fig13_legends(const std::vector<LegendRow>& rows) {
  PlotSpec s;
  s.title = "Fig. 13: empty patches along x (a mark: an empty bin at that x)";
  s.xlabel = "x / D";
  s.ylabel = "δ / D";
  s.height = 400;
  for (const auto& r : rows) {
    PlotSeries ps{gap_label(r.gap_over_D), r.legends_x_over_D,
                  std::vector<double>(r.legends_x_over_D.size(), r.gap_over_D), "points pt 5 ps 0.8"};
    s.series.push_back(ps);
  }
  double lo = 1e300, hi = -1e300;
  for (const auto& r : rows) lo = std::min(lo, r.gap_over_D), hi = std::max(hi, r.gap_over_D);
  if (lo <= hi) s.yrange = std::make_pair(lo - 0.5, hi + 0.5);
  return s;
}

static PlotSpec length_plot(const std::vector<LengthCurve>& curves) {
  PlotSpec s;
  s.xlabel = "patch length / D";
  for (const auto& c : curves) {
    PlotSeries ps{gap_label(c.gap_over_D), {}, {}, "linespoints pt 7"};
    for (const auto& [len, v] : c.by_length) ps.x.push_back(len), ps.y.push_back(v);
    s.series.push_back(ps);
  }
  return s;
}

PlotSpec fig14_patch_frequency(const std::vector<LengthCurve>& curves) {
  PlotSpec s = length_plot(curves);
  s.title = "Fig. 14: frequency of empty patches N_{ep}/t by length";
  s.ylabel = "N_{ep} / t (Hz)";
  s.logy = true;
  return s;
}

PlotSpec fig15_patch_probability(const std::vector<LengthCurve>& curves) {
  PlotSpec s = length_plot(curves);
  s.title = "Fig. 15: probability of each patch length";
  s.ylabel = "probability";
  s.yrange = std::make_pair(0.0, 1.0);
  return s;
}

JamCurve jam_curve(double gap, const JamResult& r) {
  JamCurve c;
  c.gap_over_D = gap;
  for (size_t i = 0; i < r.histogram.size(); ++i) {
    c.centre_over_t0.push_back(0.5 * (r.histogram[i].lo_over_t0 + r.histogram[i].hi_over_t0));
    c.hz.push_back(r.histogram[i].hz);
    c.baseline_hz.push_back(r.baseline[i].hz);
  }
  c.fit = r.exp_fit;
  return c;
}

PlotSpec fig16_jams(const std::vector<JamCurve>& curves, bool with_baseline) {
  PlotSpec s;
  s.title = "Fig. 16: frequency of jams N_{j}/t by survival time";
  s.xlabel = "Δt_j / t_0";
  s.ylabel = "N_j / t (Hz)";
  s.logy = true;
  for (const auto& c : curves) {
    s.series.push_back({gap_label(c.gap_over_D) + " measured", c.centre_over_t0, c.hz, "points pt 7 ps 1.2"});
    if (with_baseline) {
      // Baseline points far below anything measurable (0.1 x the smallest measured frequency) are
      // left out so that they do not squash the plot.
      double lo = 1e300;
      for (double h : c.hz) if (h > 0) lo = std::min(lo, h);
      PlotSeries b{gap_label(c.gap_over_D) + " Poisson baseline", {}, {}, "linespoints dt 3 pt 6"};
      for (size_t i = 0; i < c.hz.size(); ++i)
        if (c.baseline_hz[i] >= 0.1 * lo) b.x.push_back(c.centre_over_t0[i]), b.y.push_back(c.baseline_hz[i]);
      s.series.push_back(b);
    }
    if (c.fit) {
      char t[160];
      std::snprintf(t, sizeof t, "%s fit %.3g exp(-Δt/%.3g t_0)", gap_label(c.gap_over_D).c_str(), c.fit->A, c.fit->tau);
      s.functions.push_back({t, num(c.fit->A) + "*exp(-x/" + num(c.fit->tau) + ")"});
    }
  }
  double hi = 0;
  for (const auto& c : curves)
    for (size_t i = 0; i < c.hz.size(); ++i)
      if (c.hz[i] > 0) hi = std::max(hi, c.centre_over_t0[i]);
  if (hi > 0) s.xrange = std::make_pair(0.0, hi * 1.15 + 0.02);
  return s;
}

PlotSpec fig17_wake(const WakeSeries& w, const BurstResult& b, double t0, double gap, const WakeDetail* detail) {
  PlotSpec s;
  s.title = "Fig. 17: x-momentum in the wake, " + gap_label(gap);
  s.xlabel = "t / t_0";
  s.ylabel = "p_x = Σ m u_x / (m_0 U)";
  PlotSeries ps{"p_x", {}, w.px, "lines lw 1"};
  for (double t : w.t) ps.x.push_back(t / t0);
  s.series.push_back(ps);
  PlotSeries pk{"bursts (peaks below " + num(b.threshold) + ")", {}, {}, "points pt 7 lc rgb 'red'"};
  for (const auto& p : b.peaks) pk.x.push_back(p.t / t0), pk.y.push_back(p.px);
  s.series.push_back(pk);
  if (detail) {
    PlotSeries back{"backward part (clumps with u_x < 0)", {}, detail->px_back, "lines lw 1"};
    for (double t : detail->t) back.x.push_back(t / t0);
    s.series.push_back(back);
  }
  s.functions.push_back({"threshold", num(b.threshold)});
  s.width = 1200;
  return s;
}

PlotSpec fig_segregation(const std::vector<Composition>& parts) {
  PlotSpec s;
  s.title = "Segregation: volume fraction of each size class";
  s.xlabel = parts.empty() || parts[0].class_basis == "class" ? "size class" : "d_v class lower edge (μm)";
  s.ylabel = "volume fraction";
  s.yrange = std::make_pair(0.0, 1.0);
  for (const auto& c : parts) {
    PlotSeries ps{c.label, {}, {}, "linespoints pt 7"};
    for (const auto& [k, v] : c.classes) ps.x.push_back(k), ps.y.push_back(v.volume_fraction);
    s.series.push_back(ps);
  }
  return s;
}

}  // namespace spreadlab::analysis
