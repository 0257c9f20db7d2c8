// Geometry of sphere unions for the powder: projected area (scanline rasterisation), the
// resting pose of lowest centre of mass, aspect ratio along the principal axes.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "engine/scene/powder.h"
#include "engine/scene/powder_internal.h"
#include "engine/util/errors.h"

namespace spreadlab::powder {

namespace {

constexpr int kScanRows = 2000;

struct AreaMoments {  // integrals over the union of discs: 1, x, y, xx, yy, xy
  double a = 0, x = 0, y = 0, xx = 0, yy = 0, xy = 0;
};

AreaMoments disc_union_moments(const std::vector<SphereSpec>& s) {
  AreaMoments M;
  if (s.empty()) return M;
  double ylo = 1e300, yhi = -1e300;
  for (const auto& sp : s) {
    ylo = std::min(ylo, sp.centre.y - sp.radius);
    yhi = std::max(yhi, sp.centre.y + sp.radius);
  }
  const double h = (yhi - ylo) / kScanRows;
  std::vector<std::pair<double, double>> iv;
  iv.reserve(s.size());
  for (int k = 0; k < kScanRows; ++k) {
    const double y = ylo + (k + 0.5) * h;
    iv.clear();
    for (const auto& sp : s) {
      const double dy = y - sp.centre.y, w2 = sp.radius * sp.radius - dy * dy;
      if (w2 > 0) {
        const double w = std::sqrt(w2);
        iv.emplace_back(sp.centre.x - w, sp.centre.x + w);
      }
    }
    if (iv.empty()) continue;
    std::sort(iv.begin(), iv.end());
    double L = 0, X = 0, XX = 0;
    auto flush = [&](double lo, double hi) {
      L += hi - lo;
      X += 0.5 * (hi * hi - lo * lo);
      XX += (hi * hi * hi - lo * lo * lo) / 3.0;
    };
    double a = iv[0].first, b = iv[0].second;
    for (size_t i = 1; i < iv.size(); ++i) {
      if (iv[i].first <= b) {
        b = std::max(b, iv[i].second);
      } else {
        flush(a, b);
        a = iv[i].first;
        b = iv[i].second;
      }
    }
    flush(a, b);
    M.a += L * h;
    M.x += X * h;
    M.y += y * L * h;
    M.xx += XX * h;
    M.yy += y * y * L * h;
    M.xy += y * X * h;
  }
  return M;
}

// Support height of the union below its centre of mass in direction d (unit).
double support(const std::vector<SphereSpec>& s, const Vec3& d) {
  double h = -1e300;
  for (const auto& sp : s) h = std::max(h, dot(sp.centre, d) + sp.radius);
  return h;
}

Vec3 unit(const Vec3& v) { return v * (1.0 / norm(v)); }

// Any unit vector orthogonal to n (unit).
Vec3 orthogonal(const Vec3& n) {
  const Vec3 a = std::fabs(n.x) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  return unit(cross(n, a));
}

// The downward direction d of lowest support height h(d) = max_i (c_i . d + r_i), exactly: at the
// minimum one, two or three spheres touch the plane, and on that set of directions the touching
// spheres' common height is minimal. So the minimum is among: d = -c_i / |c_i| (one sphere); the
// lowest point of h_i on the circle where h_i = h_j (two); the two directions where h_i = h_j = h_k
// (three). All are evaluated with the full h; the lowest wins (the first, in a fixed order, on a tie).
Vec3 lowest_support_direction(const std::vector<SphereSpec>& s) {
  const size_t n = s.size();
  Vec3 best_d{0, 0, -1};
  double best = support(s, best_d);
  auto consider = [&](const Vec3& d) {
    const double h = support(s, d);
    if (h < best - 1e-13) {
      best = h;
      best_d = d;
    }
  };
  for (size_t i = 0; i < n; ++i) {
    const double l = norm(s[i].centre);
    if (l > 1e-14) consider(s[i].centre * (-1.0 / l));
  }
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      // h_i = h_j  <=>  m . d = b with m = c_i - c_j, b = r_j - r_i; minimise c_i . d on that circle
      const Vec3 m = s[i].centre - s[j].centre;
      const double lm = norm(m);
      if (lm < 1e-14) continue;
      const Vec3 mu = m * (1.0 / lm);
      const double b = (s[j].radius - s[i].radius) / lm;
      if (std::fabs(b) > 1) continue;
      const Vec3 a = s[i].centre - dot(s[i].centre, mu) * mu;  // c_i's part in the circle's plane
      const double la = norm(a);
      const Vec3 e = la > 1e-14 ? a * (1.0 / la) : orthogonal(mu);
      consider(unit(b * mu - std::sqrt(std::max(0.0, 1 - b * b)) * e));
    }
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j)
      for (size_t k = j + 1; k < n; ++k) {
        // (c_i - c_j) . d = r_j - r_i, (c_i - c_k) . d = r_k - r_i: a line p + t w; |d| = 1
        const Vec3 m1 = s[i].centre - s[j].centre, m2 = s[i].centre - s[k].centre;
        const double b1 = s[j].radius - s[i].radius, b2 = s[k].radius - s[i].radius;
        const Vec3 w = cross(m1, m2);
        const double w2 = norm2(w);
        if (w2 < 1e-24) continue;
        const Vec3 p = (b1 * cross(m2, w) + b2 * cross(w, m1)) * (1.0 / w2);  // w . p = 0
        const double q = 1 - norm2(p);
        if (q < 0) continue;
        const double t = std::sqrt(q / w2);
        consider(unit(p + t * w));
        consider(unit(p - t * w));
      }
  return best_d;
}

}  // namespace

double projected_area(const std::vector<SphereSpec>& s) { return disc_union_moments(s).a; }

std::vector<SphereSpec> at_rest_res(const std::vector<SphereSpec>& s, int resolution) {
  if (s.empty()) throw InputError("powder: a shape with no spheres");
  const ClumpTemplate T = make_clump_template(s, "", resolution);
  std::vector<SphereSpec> c = s;
  for (auto& sp : c) sp.centre -= T.com_in_input;
  if (c.size() == 1) return c;

  // Lowest centre of mass: global minimum of the support height over downward directions.
  const Vec3 d = lowest_support_direction(c);

  // Rotate d onto -z.
  const Vec3 down{0, 0, -1};
  const Vec3 ax = cross(d, down);
  const double sn = norm(ax), cs = dot(d, down);
  Quat q;
  if (sn > 1e-14) q = axis_angle(ax * (1.0 / sn), std::atan2(sn, cs));
  else if (cs < 0) q = axis_angle(Vec3{1, 0, 0}, std::numbers::pi);
  for (auto& sp : c) sp.centre = rotate(q, sp.centre);

  // Long horizontal axis of the projected area along x.
  const AreaMoments M = disc_union_moments(c);
  const double mx = M.x / M.a, my = M.y / M.a;
  const double sxx = M.xx / M.a - mx * mx, syy = M.yy / M.a - my * my, sxy = M.xy / M.a - mx * my;
  const double theta = 0.5 * std::atan2(2 * sxy, sxx - syy);
  const Quat qz = axis_angle(Vec3{0, 0, 1}, -theta);
  for (auto& sp : c) sp.centre = rotate(qz, sp.centre);
  return c;
}

std::vector<SphereSpec> at_rest(const std::vector<SphereSpec>& s) { return at_rest_res(s, 400); }

double projected_area_diameter(const std::vector<SphereSpec>& s) {
  return std::sqrt(4.0 * projected_area(at_rest(s)) / std::numbers::pi);
}

double aspect_ratio_of(const ClumpTemplate& T) {
  double ext[3];
  for (int k = 0; k < 3; ++k) {
    double lo = 1e300, hi = -1e300;
    for (size_t i = 0; i < T.centres.size(); ++i) {
      lo = std::min(lo, T.centres[i][k] - T.radii[i]);
      hi = std::max(hi, T.centres[i][k] + T.radii[i]);
    }
    ext[k] = hi - lo;
  }
  return std::max({ext[0], ext[1], ext[2]}) / std::min({ext[0], ext[1], ext[2]});
}

double aspect_ratio(const std::vector<SphereSpec>& s) {
  if (s.empty()) throw InputError("powder: a shape with no spheres");
  return aspect_ratio_of(make_clump_template(s));
}

}  // namespace spreadlab::powder
