// JKR relations shared by the kernel and the tests (physics.md section 4). gamma is the surface
// energy; the work of adhesion is w = 2 gamma.
#pragma once
#include <cmath>
#include <numbers>

namespace spreadlab::contact::jkr {

// c in d = a^2/R - c sqrt(a): c = sqrt(4 pi gamma / E*)  (m^(1/2))
inline double c_coeff(double gamma, double Estar) {
  return std::sqrt(4.0 * std::numbers::pi * gamma / Estar);
}
// Overlap at contact radius a.
inline double overlap(double a, double R, double gamma, double Estar) {
  return a * a / R - c_coeff(gamma, Estar) * std::sqrt(a);
}
// Force at contact radius a (> 0 repulsive).
inline double force(double a, double R, double gamma, double Estar) {
  return 4.0 * Estar * a * a * a / (3.0 * R) -
         4.0 * std::sqrt(std::numbers::pi * gamma * Estar) * a * std::sqrt(a);
}
// Contact radius at which the bond breaks under displacement control (dd/da = 0):
// a_c = (pi gamma R^2 / (4 E*))^(1/3).
inline double critical_radius(double R, double gamma, double Estar) {
  return std::cbrt(std::numbers::pi * gamma * R * R / (4.0 * Estar));
}
// The (negative) overlap at which the bond breaks.
inline double critical_overlap(double R, double gamma, double Estar) {
  return overlap(critical_radius(R, gamma, Estar), R, gamma, Estar);
}
// Pull-off force (largest tensile force, load control): 3 pi gamma R*.
inline double pull_off_force(double R, double gamma) { return 3.0 * std::numbers::pi * gamma * R; }

// Contact radius on the stable branch (a >= a_c) for overlap d >= critical_overlap.
// Newton on g(s) = s^4/R - c s - d with s = sqrt(a): g is convex, so Newton started to the
// right of the largest root decreases monotonically onto it. Relative accuracy 1e-12.
inline double contact_radius(double d, double R, double gamma, double Estar) {
  const double c = c_coeff(gamma, Estar);
  double s = std::max(std::cbrt(2.0 * R * c), std::sqrt(std::sqrt(2.0 * R * std::max(d, 0.0))));
  for (int it = 0; it < 60; ++it) {
    const double s3 = s * s * s;
    const double g = s3 * s / R - c * s - d;
    const double dg = 4.0 * s3 / R - c;
    if (dg <= 0) break;  // at/left of the critical point: cannot happen for d >= d_c
    const double step = g / dg;
    s -= step;
    if (std::abs(step) <= 1e-13 * s) break;
  }
  return s * s;
}

}  // namespace spreadlab::contact::jkr
