// Analysis A3 of analysis.md: the deposited volume against the gap, V = a (delta - delta_c).
// Ordinary least squares of V on delta/D (V = a x + b), delta_c/D = -b / a, R^2 of that line.
#pragma once
#include <vector>

namespace spreadlab::analysis {

struct DepositFit {
  double a = 0.0;                  // volume per unit delta/D (the unit of V, e.g. m^3)
  double delta_c_over_D = 0.0;     // zero-deposit gap
  double r2 = 0.0;                 // 1 for exact linear data
  int points = 0;
};

// Needs at least two distinct gaps and a non-zero slope; else InputError.
DepositFit fit_deposit(const std::vector<double>& gap_over_D, const std::vector<double>& volume);

}  // namespace spreadlab::analysis
