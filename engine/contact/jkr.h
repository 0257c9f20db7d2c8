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

// Newton on g(s) = s^4/R - c s - d (s = sqrt(a)) from s, to relative accuracy 1e-13 of the
// step. g is convex; started right of the largest root it decreases monotonically onto it;
// started left of it but right of the critical point (g' > 0) its first step lands right of it.
// Takes 1/R: one division per step (the step itself), not three; a contact takes ~3 steps
// (bench beds and the spreading case, session 12).
inline double sqrt_radius_newton_inv(double d, double inv_R, double c, double s) {
  for (int it = 0; it < 60; ++it) {
    const double s3 = s * s * s;
    const double g = s3 * s * inv_R - c * s - d;
    const double dg = 4.0 * s3 * inv_R - c;
    if (dg <= 0) break;  // at/left of the critical point: cannot happen for d >= d_c
    const double step = g / dg;
    s -= step;
    if (std::abs(step) <= 1e-13 * s) break;
  }
  return s;
}
inline double sqrt_radius_newton(double d, double R, double c, double s) {
  return sqrt_radius_newton_inv(d, 1.0 / R, c, s);
}

// A start right of the largest root: max((2 R c)^(1/3), (2 R d)^(1/4)).
inline double cold_start(double d, double R, double c) {
  return std::max(std::cbrt(2.0 * R * c), std::sqrt(std::sqrt(2.0 * R * std::max(d, 0.0))));
}

// Contact radius on the stable branch (a >= a_c) for overlap d >= critical_overlap.
// Newton from the cold start above. Relative accuracy 1e-12.
inline double contact_radius(double d, double R, double gamma, double Estar) {
  const double c = c_coeff(gamma, Estar);
  const double s = sqrt_radius_newton(d, R, c, cold_start(d, R, c));
  return s * s;
}

// sqrt(contact radius) (m^1/2) warm-started from s_prev, the previous step's value of the same
// contact (0 = none: cold start). The root is the same to rounding (the same 1e-13 step
// criterion); a contact that moves little between steps needs 1-2 Newton steps instead of
// 4-8 plus a cube root. Falls back to the cold start when s_prev is left of the critical point
// or the first step jumps far (a poor guess).
inline double sqrt_contact_radius_warm_inv(double d, double R, double inv_R, double c, double s_prev) {
  if (s_prev > 0) {
    const double s3 = s_prev * s_prev * s_prev;
    const double dg = 4.0 * s3 * inv_R - c;
    if (dg > 0) {
      const double g = s3 * s_prev * inv_R - c * s_prev - d;
      const double step = g / dg;
      const double s1 = s_prev - step;
      if (s1 > 0.5 * s_prev && s1 < 2.0 * s_prev) {
        if (std::abs(step) <= 1e-13 * s1) return s1;
        return sqrt_radius_newton_inv(d, inv_R, c, s1);
      }
    }
  }
  return sqrt_radius_newton_inv(d, inv_R, c, cold_start(d, R, c));
}
inline double sqrt_contact_radius_warm(double d, double R, double c, double s_prev) {
  return sqrt_contact_radius_warm_inv(d, R, 1.0 / R, c, s_prev);
}
inline double contact_radius_from(double d, double R, double gamma, double Estar, double s_prev) {
  const double s = sqrt_contact_radius_warm(d, R, c_coeff(gamma, Estar), s_prev);
  return s * s;
}

}  // namespace spreadlab::contact::jkr
