// Small fixed-size vector and quaternion maths used in the hot loops (header-only, inlined).
// Double precision throughout: overlaps are ~1e-4 of a radius, so float would lose the
// contact force; and bit-identical results need one evaluation order everywhere.
#pragma once
#include <cmath>

namespace spreadlab {

struct Vec3 {
  double x = 0, y = 0, z = 0;
  constexpr Vec3() = default;
  constexpr Vec3(double x_, double y_, double z_) : x(x_), y(y_), z(z_) {}
  constexpr Vec3& operator+=(const Vec3& o) { x += o.x; y += o.y; z += o.z; return *this; }
  constexpr Vec3& operator-=(const Vec3& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
  constexpr Vec3& operator*=(double s) { x *= s; y *= s; z *= s; return *this; }
  constexpr double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
};

constexpr Vec3 operator+(Vec3 a, const Vec3& b) { return a += b; }
constexpr Vec3 operator-(Vec3 a, const Vec3& b) { return a -= b; }
constexpr Vec3 operator-(const Vec3& a) { return {-a.x, -a.y, -a.z}; }
constexpr Vec3 operator*(Vec3 a, double s) { return a *= s; }
constexpr Vec3 operator*(double s, Vec3 a) { return a *= s; }
constexpr double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
constexpr double norm2(const Vec3& a) { return dot(a, a); }

// Unit quaternion (w, x, y, z) rotating body-frame vectors into the world frame.
struct Quat {
  double w = 1, x = 0, y = 0, z = 0;
};

constexpr Quat operator*(const Quat& a, const Quat& b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
          a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

inline Quat normalized(const Quat& q) {
  const double s = 1.0 / std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  return {q.w * s, q.x * s, q.y * s, q.z * s};
}

// sin(x)/x and cos(x) from x^2 by their Taylor series (to x^8), for x^2 < 4e-4: the
// truncation error (< 3e-20) is below double rounding. The coefficients are multiplied, not
// divided (session 12: seven divisions per call were most of a multi-sphere clump's rotation,
// which calls this five times per step); a reciprocal's rounding (1e-16 relative) sits on terms
// below 7e-5, so the result is that of the divided form to an ulp of 1.
// T: double, or a vector of doubles whose lanes are clumps (engine/core/integrate.cpp): the
// same operations either way, so the same bits lane by lane.
template <class T>
constexpr void sinc_cos_series(const T& x2, T& sinc, T& c) {
  constexpr double k6 = 1.0 / 6.0, k20 = 1.0 / 20.0, k42 = 1.0 / 42.0, k72 = 1.0 / 72.0;
  constexpr double k12 = 1.0 / 12.0, k30 = 1.0 / 30.0, k56 = 1.0 / 56.0;
  sinc = 1.0 - x2 * k6 * (1.0 - x2 * k20 * (1.0 - x2 * k42 * (1.0 - x2 * k72)));
  c = 1.0 - x2 * 0.5 * (1.0 - x2 * k12 * (1.0 - x2 * k30 * (1.0 - x2 * k56)));
}

// sin and cos of x; for |x| < 2e-2 (every rotation per time step in practice) by the series,
// so the result equals libm's to the last bit or so, and is far cheaper.
inline void sin_cos(double x, double& s, double& c) {
  if (std::abs(x) < 2e-2) {
    double sinc;
    sinc_cos_series(x * x, sinc, c);
    s = x * sinc;
  } else {
    s = std::sin(x);
    c = std::cos(x);
  }
}

// Rotation of angle `angle` (rad) about unit axis `axis`.
inline Quat axis_angle(const Vec3& axis, double angle) {
  double s, c;
  sin_cos(0.5 * angle, s, c);
  return {c, axis.x * s, axis.y * s, axis.z * s};
}

// The rotation by the angle |w| dt about w (w in rad/s, any length, 0 allowed): axis_angle(w /
// |w|, |w| dt) without the square root and the division. For a half-angle x = |w| dt / 2 below
// 2e-2 the series of sin(x)/x and cos(x) run on x^2 = dt^2 |w|^2 / 4 (sinc_cos_series);
// above, the plain form.
inline Quat rotation_by(const Vec3& w, double dt) {
  const double x2 = 0.25 * dt * dt * norm2(w);
  if (x2 < 4e-4) {
    double sinc, c;
    sinc_cos_series(x2, sinc, c);
    const double k = 0.5 * dt * sinc;  // sin(x) / |w|
    return {c, w.x * k, w.y * k, w.z * k};
  }
  const double wn = norm(w);
  return axis_angle((1.0 / wn) * w, wn * dt);
}

// The factor of one Newton step of 1/sqrt(|q|^2) from 1 and the error e = |q|^2 - 1, for any T
// as sinc_cos_series (renormalized below).
template <class T>
constexpr void renormalizing_factor(const T& w, const T& x, const T& y, const T& z, T& factor, T& e) {
  e = w * w + x * x + y * y + z * z - 1.0;
  factor = 1.0 - 0.5 * e;
}
// q / |q| for a quaternion that is unit to rounding (after a product of unit quaternions): one
// Newton step of 1/sqrt from 1, whose error (3/8 e^2 for |q|^2 = 1 + e) is below rounding for
// |e| < 1e-8; otherwise the plain form.
inline Quat renormalized(const Quat& q) {
  double s, e;
  renormalizing_factor(q.w, q.x, q.y, q.z, s, e);
  if (e > -1e-8 && e < 1e-8) return {q.w * s, q.x * s, q.y * s, q.z * s};
  return normalized(q);
}

// rotate() in components for any T (as sinc_cos_series): t = 2 q_vec x v; v' = v + w t + q_vec x t.
template <class T>
constexpr void rotate_parts(const T& qw, const T& qx, const T& qy, const T& qz, T& vx, T& vy, T& vz) {
  const T tx = 2.0 * (qy * vz - qz * vy), ty = 2.0 * (qz * vx - qx * vz), tz = 2.0 * (qx * vy - qy * vx);
  const T ox = vx + qw * tx + (qy * tz - qz * ty);
  const T oy = vy + qw * ty + (qz * tx - qx * tz);
  const T oz = vz + qw * tz + (qx * ty - qy * tx);
  vx = ox;
  vy = oy;
  vz = oz;
}
// Rotate v by q: world = R(q) * body.
constexpr Vec3 rotate(const Quat& q, const Vec3& v) {
  Vec3 o = v;
  rotate_parts(q.w, q.x, q.y, q.z, o.x, o.y, o.z);
  return o;
}

// Inverse rotation: body = R(q)^T * world.
constexpr Vec3 rotate_inv(const Quat& q, const Vec3& v) {
  return rotate(Quat{q.w, -q.x, -q.y, -q.z}, v);
}

}  // namespace spreadlab
