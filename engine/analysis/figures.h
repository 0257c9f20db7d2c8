// The paper's figures as PlotSpecs (plots.h), in normalised units. Each takes one curve per run
// so that a single run and a sweep over gaps (cross_run.h) draw the same figures.
#pragma once
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/analysis/bursts.h"
#include "engine/analysis/deposit_fit.h"
#include "engine/analysis/jams.h"
#include "engine/analysis/plots.h"
#include "engine/analysis/profiles.h"
#include "engine/analysis/segregation.h"

namespace spreadlab::analysis {

std::string gap_label(double gap_over_D);  // "δ/D = 1.5"

struct ProfileCurve { double gap_over_D; Profile profile; };
PlotSpec fig09_before_blade(const std::vector<ProfileCurve>& curves);
PlotSpec fig10_under_blade(const std::vector<ProfileCurve>& curves);

// Fig. 12: V_pt against delta/D with the fitted line.
PlotSpec fig12_deposit(const std::vector<double>& gap_over_D, const std::vector<double>& volume_m3,
                       const std::optional<DepositFit>& fit);

struct LegendRow { double gap_over_D; std::vector<double> legends_x_over_D; };
PlotSpec fig13_legends(const std::vector<LegendRow>& rows);

struct LengthCurve { double gap_over_D; std::map<double, double> by_length; };  // length/D -> value
PlotSpec fig14_patch_frequency(const std::vector<LengthCurve>& curves);
PlotSpec fig15_patch_probability(const std::vector<LengthCurve>& curves);

struct JamCurve {
  double gap_over_D;
  std::vector<double> centre_over_t0, hz, baseline_hz;
  std::optional<ExpFit> fit;  // A in Hz, tau in t0
};
JamCurve jam_curve(double gap_over_D, const JamResult& r);
PlotSpec fig16_jams(const std::vector<JamCurve>& curves, bool with_baseline);

// detail (may be null): its backward part drawn as a second line.
PlotSpec fig17_wake(const WakeSeries& s, const BurstResult& b, double t0, double gap_over_D, const WakeDetail* detail = nullptr);
PlotSpec fig_segregation(const std::vector<Composition>& parts);

}  // namespace spreadlab::analysis
