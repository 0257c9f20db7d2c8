#include "engine/core/integrate.h"

#include <cmath>

#include "engine/core/forces.h"
#include "engine/core/model.h"
#include "engine/core/state.h"

namespace spreadlab {

namespace {

inline Vec3 omega_of(const Quat& q, const Vec3& L, const ClumpType& t) {
  if (t.isotropic) return t.inv_inertia.x * L;  // no rotation needed
  const Vec3 lb = rotate_inv(q, L);
  return rotate(q, Vec3{lb.x * t.inv_inertia.x, lb.y * t.inv_inertia.y, lb.z * t.inv_inertia.z});
}

// Exact free rotation about body axis `axis` for time h, given body-frame momentum lb.
inline void rotate_about(int axis, double h, const Vec3& inv_I, Quat& q, Vec3& lb) {
  const double w = (axis == 0 ? lb.x * inv_I.x : axis == 1 ? lb.y * inv_I.y : lb.z * inv_I.z);
  const double ang = w * h;
  // the half angle's sine and cosine make the quaternion below; the momentum turns by the
  // full angle, from them by the double-angle formulas (one series or libm call, not two)
  double hs, hc;
  sin_cos(0.5 * ang, hs, hc);
  const double s = 2.0 * hs * hc, c = 1.0 - 2.0 * hs * hs;
  // the body turns by +ang about the axis, so body components of L turn by -ang
  Vec3 nl = lb;
  if (axis == 0) {
    nl.y = c * lb.y + s * lb.z;
    nl.z = -s * lb.y + c * lb.z;
  } else if (axis == 1) {
    nl.z = c * lb.z + s * lb.x;
    nl.x = -s * lb.z + c * lb.x;
  } else {
    nl.x = c * lb.x + s * lb.y;
    nl.y = -s * lb.x + c * lb.y;
  }
  lb = nl;
  // q * r for r = (hc, hs e_axis): the product with r's two zero components left out (16 ->
  // 8 multiplications; the terms dropped are exact zeros)
  const Quat a = q;
  if (axis == 0) {
    q = {a.w * hc - a.x * hs, a.w * hs + a.x * hc, a.y * hc + a.z * hs, a.z * hc - a.y * hs};
  } else if (axis == 1) {
    q = {a.w * hc - a.y * hs, a.x * hc - a.z * hs, a.w * hs + a.y * hc, a.z * hc + a.x * hs};
  } else {
    q = {a.w * hc - a.z * hs, a.x * hc + a.y * hs, a.y * hc - a.x * hs, a.w * hs + a.z * hc};
  }
}

}  // namespace

void update_omega(const Model& m, State& s) {
  const size_t nc = s.n_clumps();
#pragma omp parallel for schedule(static)
  for (size_t c = 0; c < nc; ++c)
    s.omega[c] = omega_of(s.quat[c], s.angmom[c], m.types[static_cast<size_t>(s.clump_type[c])]);
}

void first_half_clump(const Model& m, State& s, size_t c) {
  const double dt = m.stepping.dt, h = 0.5 * dt;
  const double width = m.domain.periodic_y ? m.domain.width : 0.0;
  const ClumpType& t = m.types[static_cast<size_t>(s.clump_type[c])];
  const ClumpLoad L = kick_load(m, s, c);
  s.vel[c] += (h * t.inv_mass) * L.force;
  s.angmom[c] += h * L.torque;
  Vec3 p = s.pos[c] + dt * s.vel[c];
  if (width > 0) {
    if (p.y < 0) p.y += width;
    else if (p.y >= width) p.y -= width;
  }
  s.pos[c] = p;
  if (t.lone_at_origin && t.isotropic) {
    // a sphere: nothing depends on its orientation (no offset to rotate, omega = L / I), so
    // it is not integrated; quat keeps the value it was inserted with (as LIGGGHTS' and
    // LAMMPS' spheres have none). Saves the rotation, its series and the renormalisation.
    s.omega[c] = t.inv_inertia.x * s.angmom[c];
    return;
  }
  Quat q = s.quat[c];
  if (t.isotropic) {  // one exact rotation about omega
    q = rotation_by(t.inv_inertia.x * s.angmom[c], dt) * q;
  } else {
    const Vec3& inv_I = t.inv_inertia;
    Vec3 lb = rotate_inv(q, s.angmom[c]);
    rotate_about(0, h, inv_I, q, lb);
    rotate_about(1, h, inv_I, q, lb);
    rotate_about(2, dt, inv_I, q, lb);
    rotate_about(1, h, inv_I, q, lb);
    rotate_about(0, h, inv_I, q, lb);
  }
  q = renormalized(q);
  s.quat[c] = q;
  s.omega[c] = omega_of(q, s.angmom[c], t);
}

void second_half_clump(const Model& m, State& s, size_t c, const ClumpLoad& L) {
  const double h = 0.5 * m.stepping.dt;
  const ClumpType& t = m.types[static_cast<size_t>(s.clump_type[c])];
  s.vel[c] += (h * t.inv_mass) * L.force;
  s.angmom[c] += h * L.torque;
  s.omega[c] = omega_of(s.quat[c], s.angmom[c], t);
}

void spheres_clump(const Model& m, State& s, size_t c) {
  const ClumpType& type = m.types[static_cast<size_t>(s.clump_type[c])];
  const ClumpTemplate& t = type.shape;
  const int first = s.clump_first_sphere[c];
  if (type.lone_at_origin) {  // rotate(q, +0) is +0 for every unit q: the same bits, no rotation
    s.sphere_offset[first] = Vec3{};
    s.sphere_pos[first] = s.pos[c] + Vec3{};  // (+ 0: -0 becomes +0, as in the sum below)
    return;
  }
  for (size_t k = 0; k < t.centres.size(); ++k) {
    const Vec3 off = rotate(s.quat[c], t.centres[k]);
    s.sphere_offset[first + k] = off;
    s.sphere_pos[first + k] = s.pos[c] + off;
  }
}

void integrate_first_half(const Model& m, State& s) {
  const size_t nc = s.n_clumps();
#pragma omp parallel for schedule(static)
  for (size_t c = 0; c < nc; ++c) first_half_clump(m, s, c);
}

void integrate_second_half(const Model& m, State& s) {
  const size_t nc = s.n_clumps();
#pragma omp parallel for schedule(static)
  for (size_t c = 0; c < nc; ++c) second_half_clump(m, s, c, kick_load(m, s, c));
  s.time += m.stepping.dt;
  ++s.step;
}

void update_spheres(const Model& m, State& s) {
  const size_t nc = s.n_clumps();
#pragma omp parallel for schedule(static)
  for (size_t c = 0; c < nc; ++c) spheres_clump(m, s, c);
}

}  // namespace spreadlab
