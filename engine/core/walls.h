// Walls: planes, the analytic rough base (an infinite row of cylinders along y, nearest ones
// found from x in O(1), no mesh) and the blade box with a prescribed velocity. Walls have
// infinite mass. Each query lists the wall contacts a sphere may have, with the data the
// contact law needs; compute_contacts evaluates them.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "engine/core/model.h"
#include "engine/core/state.h"
#include "engine/core/vec3.h"

namespace spreadlab {

// Wall ids in WallContact keys.
inline constexpr uint32_t kWallBase = 0, kWallBlade = 1, kWallPlane0 = 2;

struct WallHit {
  uint32_t key;     // (id << 24 | sub) + 1
  Vec3 n;           // unit normal from the wall to the sphere centre
  double overlap;   // m (> 0 compressed)
  double Rstar;     // m, effective radius of the sphere-wall contact
  Vec3 wall_vel;    // m/s, velocity of the wall at the contact
  int material;
};

inline uint32_t wall_key(uint32_t id, uint32_t sub) { return ((id << 24) | (sub & 0xFFFFFFu)) + 1u; }

// The walls a sphere may be near, as bits: the base and the planes (the walls that do not move),
// and the blade.
inline constexpr uint8_t kNearStatic = 1, kNearBlade = 2, kNearAny = kNearStatic | kNearBlade;

// Which walls a sphere at p (radius r) is within `range` + a margin of touching: `margin` for
// the base and planes, `blade_margin` for the blade at `blade` (and a relative 1e-6 for
// rounding). A wall whose bit is clear is not found by for_wall_hits while the sphere and the
// wall together have moved less than its margin (the distance to a plane, a cylinder or a box
// changes by at most the sum of both moves). The base by the height above its axes alone (as
// for_wall_hits' shortcut); a plane whose normal has a y part in a periodic domain is always
// near (a sphere's y is wrapped).
inline uint8_t walls_near(const Model& m, const BladeState& blade, const Vec3& p, double r, double range,
                          double margin, double blade_margin) {
  const double reach = r + range + margin, reach_blade = r + range + blade_margin;
  uint8_t near = 0;
  const CylinderBase& b = m.base;
  if (b.enabled && b.count > 0 && p.z - b.z_axis < (reach + b.radius) * (1 + 1e-6)) near |= kNearStatic;
  for (const Plane& pl : m.planes)
    if ((m.domain.periodic_y && pl.normal.y != 0) || !(dot(p - pl.point, pl.normal) >= reach * (1 + 1e-6)))
      near |= kNearStatic;
  if (m.blade.enabled) {
    const double cx = std::clamp(p.x, blade.x_front - m.blade.thickness, blade.x_front);
    const double cz = std::clamp(p.z, blade.z_edge, blade.z_edge + m.blade.height);
    const double dx = p.x - cx, dz = p.z - cz;
    if (!(dx * dx + dz * dz >= reach_blade * reach_blade * (1 + 1e-6))) near |= kNearBlade;
  }
  return near;
}

// Calls f(WallHit) for every wall within `range` of touching the sphere (centre p, radius r).
// `near` without kNearStatic skips the base and the planes, without kNearBlade the blade (walls
// that walls_near found farther from the sphere than both have moved since).
template <class F>
void for_wall_hits(const Model& m, const BladeState& blade, const Vec3& p, double r, double range,
                   F&& f, uint8_t near = kNearAny) {
  const bool statics = near & kNearStatic;
  const double reach = r + range;
  // the rough base: the two cylinders either side of x (no more can touch, as pitch >= 2 Rc)
  // A sphere higher above the axes than reach + Rc touches no cylinder: the distance d below is
  // at least |dz| (1 - 2 eps) to rounding, so with the 1e-9 margin every cylinder the shortcut
  // skips would fail `d >= reach + Rc` too: the same hits, bit for bit, without the floor and
  // the square roots for most spheres of a heap (they were ~10 % of a spreading run, session 15).
  // Within reach, a squared distance clearly beyond it skips the root likewise.
  const CylinderBase& b = m.base;
  const double dz = p.z - b.z_axis, reach_c = reach + b.radius;
  if (statics && b.enabled && b.count > 0 && dz < reach_c * (1 + 1e-9)) {
    const double far2 = reach_c * reach_c * (1 + 1e-9);
    const long k0 = static_cast<long>(std::floor((p.x - b.x_first) / b.pitch));
    for (long k = k0; k <= k0 + 1; ++k) {
      if (k < 0 || k >= b.count) continue;
      const double dx = p.x - (b.x_first + k * b.pitch);
      const double d2 = dx * dx + dz * dz;
      if (d2 > far2) continue;
      const double d = std::sqrt(d2);
      if (d >= reach_c || d <= 0) continue;
      // sphere on cylinder: principal radii r Rc/(r+Rc) (across) and r (along the axis);
      // Hertz for the elliptical contact with the geometric mean (Johnson 1985, sec. 4.2)
      const double Rs = std::sqrt(r * b.radius / (r + b.radius) * r);
      f(WallHit{wall_key(kWallBase, static_cast<uint32_t>(k)), {dx / d, 0, dz / d},
                r + b.radius - d, Rs, {}, b.material});
    }
  }
  // the blade: a box x in [x_front - thickness, x_front], z in [z_edge, z_edge + height]
  if (m.blade.enabled && (near & kNearBlade)) {
    const double x0 = blade.x_front - m.blade.thickness, x1 = blade.x_front;
    const double z0 = blade.z_edge, z1 = blade.z_edge + m.blade.height;
    const double cx = std::clamp(p.x, x0, x1), cz = std::clamp(p.z, z0, z1);
    const double dx = p.x - cx, dz = p.z - cz;
    const double d2 = dx * dx + dz * dz;
    const Vec3 wv{blade.speed, 0, blade.vz};
    if (d2 > 0) {
      if (d2 < reach * reach) {
        const double d = std::sqrt(d2);
        f(WallHit{wall_key(kWallBlade, 0), {dx / d, 0, dz / d}, r - d, r, wv, m.blade.material});
      }
    } else {  // centre inside the blade (only after a violent event): push out the nearest face
      const double pen[4] = {p.x - x0, x1 - p.x, p.z - z0, z1 - p.z};
      const Vec3 nrm[4] = {{-1, 0, 0}, {1, 0, 0}, {0, 0, -1}, {0, 0, 1}};
      int best = 0;
      for (int q = 1; q < 4; ++q)
        if (pen[q] < pen[best]) best = q;
      f(WallHit{wall_key(kWallBlade, 0), nrm[best], r + pen[best], r, wv, m.blade.material});
    }
  }
  for (size_t i = 0; statics && i < m.planes.size(); ++i) {
    const Plane& pl = m.planes[i];
    const double d = dot(p - pl.point, pl.normal);
    if (d < reach)
      f(WallHit{wall_key(kWallPlane0 + static_cast<uint32_t>(i), 0), pl.normal, r - d, r, {},
                pl.material});
  }
}

}  // namespace spreadlab
