// Analyses A1 (velocity "before blade", Fig. 9) and A2 ("under blade", Fig. 10).
//
// The run recorder accumulates binned means and writes two CSV files (this is their format):
//   profile_before.csv   header `H_over_D,ux_over_U,samples`
//   profile_under.csv    header `l_over_D,ux_over_U,samples`
// one row per bin in increasing position: the bin centre over D, the mean of u_x / U over every
// (clump, sample time) pair whose centre lay in the bin during the analysed window, and the
// number of such pairs (an integer >= 0; a bin with 0 samples has ux_over_U 0 and is ignored).
// A1 bins (before_blade_accumulator): z from the base, 11 bins D high, stride D/2 (50 %
// overlap), centres H = 0.5 D ... 5.5 D, region x from the blade's front face to 6 D ahead.
// A2 bins (under_blade_accumulator): l from the blade's front tip (l < 0 under the blade),
// 20 bins of 2 D side by side, z from 0 to delta; default l from -19 D to 21 D, so that one bin
// spans the tip (l/D from -1 to 1) and one is centred at l/D = 2 (assumed; the paper does not
// give the range). ProfileAccumulator is what the recorder may use to write the files.
#pragma once
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace spreadlab::analysis {

struct Profile {
  std::string name;        // file name
  std::string coordinate;  // "H_over_D" or "l_over_D"
  std::vector<double> pos_over_D, ux_over_U, samples;
};

// Bins [lo + i stride, lo + i stride + width) for i < n, all over D. A clump adds to every bin
// holding its position (two with 50 % overlap).
class ProfileAccumulator {
 public:
  ProfileAccumulator(double lo_over_D, double width_over_D, double stride_over_D, int n);
  void add(double pos_over_D, double ux_over_U);
  int bins() const { return n_; }
  double centre(int i) const { return lo_ + i * stride_ + 0.5 * width_; }
  Profile profile(const std::string& coordinate) const;
  std::string csv(const std::string& coordinate) const;  // the file format above

 private:
  double lo_, width_, stride_;
  int n_;
  std::vector<double> sum_, count_;
};

ProfileAccumulator before_blade_accumulator();                       // A1: 11 x D, stride D/2
ProfileAccumulator under_blade_accumulator(double l_from_over_D = -19.0);  // A2: 20 x 2 D

// coordinate: the position column's name. InputError on bad files (samples < 0, positions not
// increasing, ...).
Profile parse_profile_csv(std::string_view text, const std::string& name, const std::string& coordinate);
Profile read_profile_csv(const std::string& path, const std::string& coordinate);

struct BeforeBladeSummary {
  std::optional<double> ux_at_gap;        // interpolated at H = delta (paper ~0.86)
  std::optional<double> ux_at_half_D;     // the bin centred at H = 0.5 D
  std::optional<double> plateau;          // mean over bins with H >= delta + D (H1)
  std::optional<double> band_gradient;    // least-squares slope (U/D) over bins with H <= delta
};
BeforeBladeSummary summarize_before(const Profile& p, double gap_over_D);

struct UnderBladeSummary {
  std::optional<double> l_at_max, ux_max;
  std::optional<double> gradient_at_l1;   // slope (U/D) of the interpolated profile at l = 1 D
  std::optional<double> ux_last;          // the farthest bin with samples (plateau level)
};
UnderBladeSummary summarize_under(const Profile& p);

nlohmann::json profile_json(const Profile& p);  // {"pos_over_D": [...], "ux_over_U": [...], "samples": [...]}
nlohmann::json to_json(const BeforeBladeSummary& s);
nlohmann::json to_json(const UnderBladeSummary& s);

// Linear interpolation over bins with samples > 0; nullopt outside their range.
std::optional<double> interpolate(const Profile& p, double pos_over_D);

}  // namespace spreadlab::analysis
