#include "render/engine_view/synthetic_snapshot.h"

#include <algorithm>
#include <cmath>

#include "render/synthetic_scene.h"

namespace spreadlab::render {

record::Snapshot make_synthetic_snapshot(int spheres, uint32_t seed) {
  SyntheticSceneOptions so;
  so.spheres = spheres;
  so.seed = seed;
  so.chain_fraction = 0.f;
  so.overlay = false;
  const SceneView v = make_synthetic_scene(so);
  record::Snapshot s;
  s.D = so.D;
  s.U = 0.08;
  s.t0 = s.D / s.U;
  s.time = 3.21 * s.t0;
  s.gap = so.gap_over_D * so.D;
  s.width = so.width_over_D * so.D;
  s.length = v.domain_hi[0];
  s.cylinder_d = so.D;
  s.blade_x_front = v.blade_front_x;
  s.blade_z_edge = v.blade_edge_z;
  s.blade_speed = s.U;
  s.blade_thickness = v.boxes[0].hi[0] - v.boxes[0].lo[0];
  s.blade_height = v.boxes[0].hi[2] - v.boxes[0].lo[2];
  s.spheres.reserve(v.spheres.size());
  for (const auto& sp : v.spheres) s.spheres.push_back({{sp.centre[0], sp.centre[1], sp.centre[2]}, sp.radius, sp.clump});
  const uint32_t nc = v.spheres.empty() ? 0 : v.spheres.back().clump + 1;
  s.clumps.resize(nc);
  for (uint32_t c = 0; c < nc; ++c) {
    auto& k = s.clumps[c];
    k = {};
    k.quat[0] = 1;
    k.first_sphere = 2 * c;
    k.n_spheres = std::min<uint32_t>(2, uint32_t(s.spheres.size()) - 2 * c);
    double p[3] = {0, 0, 0};
    for (uint32_t i = 0; i < k.n_spheres; ++i)
      for (int d = 0; d < 3; ++d) p[d] += s.spheres[k.first_sphere + i].pos[d];
    for (int d = 0; d < 3; ++d) k.pos[d] = p[d] / k.n_spheres;
    // The heap moves with the blade near it, the layer is at rest.
    const double ahead = (k.pos[0] - s.blade_x_front) / s.D;
    k.vel[0] = ahead > 0 ? s.U * std::exp(-ahead / 4.0) : 0.0;
    k.vel[2] = ahead > 0 ? 0.2 * s.U * std::exp(-ahead / 4.0) : 0.0;
    k.size_class = int32_t(std::lround(v.spheres[k.first_sphere].value));
    k.d_v = float(2 * s.spheres[k.first_sphere].radius);
  }
  // Contacts: touching spheres of different clumps among near neighbours in the list.
  for (uint32_t i = 0; i < s.spheres.size(); ++i)
    for (uint32_t j = i + 1; j < std::min<uint32_t>(uint32_t(s.spheres.size()), i + 40); ++j) {
      const auto& a = s.spheres[i];
      const auto& b = s.spheres[j];
      if (a.clump == b.clump) continue;
      const float dx = a.pos[0] - b.pos[0], dy = a.pos[1] - b.pos[1], dz = a.pos[2] - b.pos[2];
      const float d = std::sqrt(dx * dx + dy * dy + dz * dz), reach = 1.05f * (a.radius + b.radius);
      if (d >= reach) continue;
      const float near_blade = float(std::exp(-std::abs(a.pos[0] - s.blade_x_front) / (6 * s.D)));
      s.contacts.push_back({i, j, 1e-6f * (reach - d) / reach * 20.f * (0.3f + 2.f * near_blade)});
    }
  return s;
}

}  // namespace spreadlab::render
