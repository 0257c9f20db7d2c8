#include "engine/core/clump_template.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>

#include <Eigen/Dense>

#include "engine/util/errors.h"

namespace spreadlab {

double ClumpTemplate::d_v() const { return std::cbrt(6.0 * volume / std::numbers::pi); }
double ClumpTemplate::min_radius() const { return *std::min_element(radii.begin(), radii.end()); }
double ClumpTemplate::max_radius() const { return *std::max_element(radii.begin(), radii.end()); }

namespace {

struct Moments {  // integrals over the union: 1, x, y, z, xx, yy, zz, xy, xz, yz
  double m[10] = {};
};

Moments integrate_union(const std::vector<SphereSpec>& s, int res) {
  double xlo = 1e300, xhi = -1e300, ylo = 1e300, yhi = -1e300;
  for (const auto& sp : s) {
    xlo = std::min(xlo, sp.centre.x - sp.radius);
    xhi = std::max(xhi, sp.centre.x + sp.radius);
    ylo = std::min(ylo, sp.centre.y - sp.radius);
    yhi = std::max(yhi, sp.centre.y + sp.radius);
  }
  const double hx = (xhi - xlo) / res, hy = (yhi - ylo) / res, area = hx * hy;
  Moments M;
  std::vector<std::pair<double, double>> iv;
  iv.reserve(s.size());
  for (int i = 0; i < res; ++i) {
    const double x = xlo + (i + 0.5) * hx;
    for (int j = 0; j < res; ++j) {
      const double y = ylo + (j + 0.5) * hy;
      iv.clear();
      for (const auto& sp : s) {
        const double dx = x - sp.centre.x, dy = y - sp.centre.y;
        const double h2 = sp.radius * sp.radius - dx * dx - dy * dy;
        if (h2 > 0) {
          const double h = std::sqrt(h2);
          iv.emplace_back(sp.centre.z - h, sp.centre.z + h);
        }
      }
      if (iv.empty()) continue;
      std::sort(iv.begin(), iv.end());
      // merge the chords and integrate 1, z, z^2 exactly on each merged interval
      double L = 0, Z = 0, ZZ = 0;
      double a = iv[0].first, b = iv[0].second;
      auto flush = [&](double lo, double hi) {
        L += hi - lo;
        Z += 0.5 * (hi * hi - lo * lo);
        ZZ += (hi * hi * hi - lo * lo * lo) / 3.0;
      };
      for (size_t k = 1; k < iv.size(); ++k) {
        if (iv[k].first <= b) {
          b = std::max(b, iv[k].second);
        } else {
          flush(a, b);
          a = iv[k].first;
          b = iv[k].second;
        }
      }
      flush(a, b);
      M.m[0] += L * area;
      M.m[1] += x * L * area;
      M.m[2] += y * L * area;
      M.m[3] += Z * area;
      M.m[4] += x * x * L * area;
      M.m[5] += y * y * L * area;
      M.m[6] += ZZ * area;
      M.m[7] += x * y * L * area;
      M.m[8] += x * Z * area;
      M.m[9] += y * Z * area;
    }
  }
  return M;
}

}  // namespace

ClumpTemplate make_clump_template(const std::vector<SphereSpec>& spheres, const std::string& name,
                                  int resolution) {
  if (spheres.empty()) throw InputError("clump template '" + name + "': no spheres");
  for (const auto& s : spheres)
    if (!(s.radius > 0) || !std::isfinite(s.centre.x) || !std::isfinite(s.centre.y) ||
        !std::isfinite(s.centre.z))
      throw InputError("clump template '" + name + "': sphere with non-positive radius or non-finite centre");
  ClumpTemplate t;
  t.name = name;
  if (spheres.size() == 1) {  // exact
    const double r = spheres[0].radius;
    t.centres = {Vec3{}};
    t.radii = {r};
    t.volume = 4.0 / 3.0 * std::numbers::pi * r * r * r;
    const double I = 0.4 * t.volume * r * r;
    t.inertia_per_density = {I, I, I};
    t.com_in_input = spheres[0].centre;
    t.bounding_radius = r;
    return t;
  }
  const Moments M = integrate_union(spheres, resolution);
  const double V = M.m[0];
  const Vec3 c{M.m[1] / V, M.m[2] / V, M.m[3] / V};
  // second moments about the centre of mass
  const double xx = M.m[4] - V * c.x * c.x, yy = M.m[5] - V * c.y * c.y, zz = M.m[6] - V * c.z * c.z;
  const double xy = M.m[7] - V * c.x * c.y, xz = M.m[8] - V * c.x * c.z, yz = M.m[9] - V * c.y * c.z;
  Eigen::Matrix3d I;
  I << yy + zz, -xy, -xz, -xy, xx + zz, -yz, -xz, -yz, xx + yy;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
  Eigen::Matrix3d R = es.eigenvectors();  // columns: principal axes in the input frame
  if (R.determinant() < 0) R.col(2) *= -1.0;
  const Eigen::Quaterniond q(R);
  t.principal_to_input = normalized(Quat{q.w(), q.x(), q.y(), q.z()});
  t.inertia_per_density = {es.eigenvalues()(0), es.eigenvalues()(1), es.eigenvalues()(2)};
  t.volume = V;
  t.com_in_input = c;
  for (const auto& s : spheres) {
    const Vec3 b = rotate_inv(t.principal_to_input, s.centre - c);
    t.centres.push_back(b);
    t.radii.push_back(s.radius);
    t.bounding_radius = std::max(t.bounding_radius, norm(b) + s.radius);
  }
  return t;
}

}  // namespace spreadlab
