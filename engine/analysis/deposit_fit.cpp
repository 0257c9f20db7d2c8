#include "engine/analysis/deposit_fit.h"

#include <cmath>

#include "engine/util/errors.h"

namespace spreadlab::analysis {

DepositFit fit_deposit(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size()) throw InputError("deposit fit: gaps and volumes differ in number");
  const size_t n = x.size();
  if (n < 2) throw InputError("deposit fit (A3): needs runs at two or more gaps, got " + std::to_string(n));
  double mx = 0, my = 0;
  for (size_t i = 0; i < n; ++i) mx += x[i], my += y[i];
  mx /= n;
  my /= n;
  double sxx = 0, sxy = 0, syy = 0;
  for (size_t i = 0; i < n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (!(sxx > 0.0)) throw InputError("deposit fit (A3): all runs have the same gap");
  DepositFit f;
  f.points = static_cast<int>(n);
  f.a = sxy / sxx;
  if (f.a == 0.0) throw InputError("deposit fit (A3): the deposited volume does not change with the gap");
  const double b = my - f.a * mx;
  f.delta_c_over_D = -b / f.a;
  double ss_res = 0;
  for (size_t i = 0; i < n; ++i) {
    const double e = y[i] - (f.a * x[i] + b);
    ss_res += e * e;
  }
  f.r2 = syy > 0.0 ? 1.0 - ss_res / syy : 1.0;
  return f;
}

}  // namespace spreadlab::analysis
