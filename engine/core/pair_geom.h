// The geometry and kinematics of one sphere-sphere contact, as the force stage computes it
// (forces.cpp pair_row) and as its vector-lane form must reproduce bit for bit
// (engine/contact/kernels_lanes.h, tested in tests/core/test_pair_lanes.cpp).
#pragma once
#include <cmath>

#include "engine/contact/law.h"
#include "engine/core/vec3.h"

namespace spreadlab {

// The two spheres' side of a contact: their clumps' motion and the sphere's offset.
struct PairSide {
  Vec3 vel, omega, offset;  // m/s, rad/s (the clump's), m (the sphere's centre from the clump's)
  double radius = 0;        // m
  double mass = 0;          // kg, the clump's
};

// The contact of sphere i with sphere j at d = pos_i - pos_j (minimum image), dist2 = |d|^2 > 0.
// li, lj: the centres (i's; j's image) to the contact point (m).
inline contact::Geom pair_geom(const Vec3& d, double dist2, const PairSide& a, const PairSide& b, double dt,
                               Vec3& li, Vec3& lj) {
  const double ri = a.radius, rj = b.radius, sum = ri + rj;
  const double dist = std::sqrt(dist2);
  contact::Geom g;
  g.n = (1.0 / dist) * d;
  g.overlap = sum - dist;
  li = -(ri - 0.5 * g.overlap) * g.n;  // sphere i centre -> contact point
  lj = (rj - 0.5 * g.overlap) * g.n;   // sphere j centre (image) -> contact point
  const Vec3 vi = a.vel + cross(a.omega, a.offset + li);
  const Vec3 vj = b.vel + cross(b.omega, b.offset + lj);
  const Vec3 vr = vi - vj;
  g.vn = dot(vr, g.n);
  g.vt = vr - g.vn * g.n;
  g.w_rel = a.omega - b.omega;
  g.Rstar = ri * rj / sum;
  g.mstar = a.mass * b.mass / (a.mass + b.mass);
  g.dt = dt;
  return g;
}

}  // namespace spreadlab
