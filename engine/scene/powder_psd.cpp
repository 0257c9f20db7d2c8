// The number size distribution of d_a (piecewise-linear CDF), its classes, and the sampling of
// a powder population.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "engine/scene/powder.h"
#include "engine/util/errors.h"

namespace spreadlab::powder {

namespace {

std::string um(double m) {
  char b[32];
  std::snprintf(b, sizeof b, "%g um", m * 1e6);
  return b;
}

}  // namespace

Psd Psd::paper() {
  Psd p;
  p.d = {15e-6, 20e-6, 32e-6, 45e-6, 55e-6};
  p.F = {0.0, 0.10, 0.50, 0.90, 1.00};
  p.class_edges = {15e-6, 25e-6, 35e-6, 45e-6, 55e-6};
  return p;
}

void Psd::validate() const {
  if (d.size() < 2 || d.size() != F.size())
    throw InputError("powder size distribution: needs >= 2 knots and as many diameters as CDF values");
  for (size_t k = 0; k < d.size(); ++k) {
    if (!std::isfinite(d[k]) || !(d[k] > 0))
      throw InputError("powder size distribution: knot " + std::to_string(k) + " diameter must be > 0");
    if (!std::isfinite(F[k]) || F[k] < 0 || F[k] > 1)
      throw InputError("powder size distribution: knot " + std::to_string(k) + " CDF must be in [0, 1]");
    if (k > 0 && !(d[k] > d[k - 1]))
      throw InputError("powder size distribution: knot diameters must increase (knot " + std::to_string(k) + ")");
    if (k > 0 && F[k] < F[k - 1])
      throw InputError("powder size distribution: CDF must not decrease (knot " + std::to_string(k) + ")");
  }
  if (F.front() != 0 || F.back() != 1)
    throw InputError("powder size distribution: CDF must start at 0 and end at 1");
  if (class_edges.size() < 2)
    throw InputError("powder size classes: needs >= 2 class edges");
  for (size_t k = 0; k < class_edges.size(); ++k) {
    if (!std::isfinite(class_edges[k]) || !(class_edges[k] > 0))
      throw InputError("powder size classes: edge " + std::to_string(k) + " must be > 0");
    if (k > 0 && !(class_edges[k] > class_edges[k - 1]))
      throw InputError("powder size classes: edges must increase (edge " + std::to_string(k) + ")");
  }
  if (class_edges.front() > d.front() || class_edges.back() < d.back())
    throw InputError("powder size classes: edges " + um(class_edges.front()) + " .. " +
                     um(class_edges.back()) + " must cover the distribution " + um(d.front()) +
                     " .. " + um(d.back()));
  if (!std::isfinite(fines_fraction) || fines_fraction < 0 || fines_fraction >= 1)
    throw InputError("powder fines fraction must be in [0, 1)");
  if (fines_fraction > 0 && (!std::isfinite(fines_min) || !(fines_min > 0) || !(fines_min < d.front())))
    throw InputError("powder fines_min must be > 0 and below the smallest diameter " + um(d.front()));
}

double Psd::sample(double u) const {
  u = std::clamp(u, 0.0, 1.0);
  // first knot with F >= u; linear between it and the one before (flat segments skipped)
  const auto it = std::lower_bound(F.begin(), F.end(), u);
  const size_t k = static_cast<size_t>(it - F.begin());
  if (k == 0) return d.front();
  if (k >= F.size()) return d.back();
  const double f0 = F[k - 1], f1 = F[k];
  if (f1 == f0) return d[k];
  return d[k - 1] + (d[k] - d[k - 1]) * (u - f0) / (f1 - f0);
}

double Psd::cdf(double x) const {
  if (x <= d.front()) return 0.0;
  if (x >= d.back()) return 1.0;
  const size_t k = static_cast<size_t>(std::upper_bound(d.begin(), d.end(), x) - d.begin());
  return F[k - 1] + (F[k] - F[k - 1]) * (x - d[k - 1]) / (d[k] - d[k - 1]);
}

int Psd::size_class(double x) const {
  if (!(x >= class_edges.front()) || x > class_edges.back()) return -1;
  if (x == class_edges.back()) return n_classes() - 1;
  return static_cast<int>(std::upper_bound(class_edges.begin(), class_edges.end(), x) -
                          class_edges.begin()) - 1;
}

std::vector<double> Psd::class_fractions() const {
  std::vector<double> f;
  for (int c = 0; c < n_classes(); ++c) f.push_back(cdf(class_edges[c + 1]) - cdf(class_edges[c]));
  return f;
}

std::vector<PowderClump> sample_powder(int n, const Psd& psd, const ShapeSet& shapes, uint64_t seed,
                                       ShapeMode mode) {
  psd.validate();
  if (n < 0) throw InputError("powder: negative clump count");
  if (static_cast<int>(shapes.classes.size()) != psd.n_classes())
    throw InputError("powder: the shape set has " + std::to_string(shapes.classes.size()) +
                     " classes but the size distribution " + std::to_string(psd.n_classes()));
  for (size_t c = 0; c < shapes.classes.size(); ++c)
    if (shapes.classes[c].empty())
      throw InputError("powder: the shape set has no template for class " + std::to_string(c));
  std::mt19937_64 g(seed);
  std::vector<PowderClump> out;
  out.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    // always three draws per clump, so that clump i depends only on (seed, i)
    const double u_fine = uniform01(g), u_d = uniform01(g), u_shape = uniform01(g);
    PowderClump p;
    if (u_fine < psd.fines_fraction) {
      p.cls = -1;
      p.shape = -1;
      p.d_a = psd.fines_min + (psd.d.front() - psd.fines_min) * u_d;
      p.spheres = {SphereSpec{Vec3{}, 0.5 * p.d_a}};
    } else {
      p.d_a = psd.sample(u_d);
      p.cls = std::max(0, psd.size_class(p.d_a));
      const int m = static_cast<int>(shapes.classes[p.cls].size());
      p.shape = std::min(m - 1, static_cast<int>(u_shape * m));
      p.spheres = mode == ShapeMode::Spheres ? volume_equivalent_sphere(shapes, p.cls, p.shape, p.d_a)
                                             : scaled_spheres(shapes, p.cls, p.shape, p.d_a);
    }
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace spreadlab::powder
