#include "render/synthetic_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace spreadlab::render {
namespace {
struct Rng {  // splitmix64: portable, deterministic
  uint64_t s;
  uint64_t next() {
    uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  float uniform() { return float(next() >> 40) / float(1u << 24); }
};
}  // namespace

SceneView make_synthetic_scene(const SyntheticSceneOptions& o) {
  SceneView v;
  const float D = o.D, W = o.width_over_D * D, g = o.gap_over_D * D, s = 0.92f * D;  // lattice spacing
  const int N = std::max(o.spheres, 1);
  // Cells: (W/s) * [Lh*g + Lh^2/4] / s^2 = N with the layer length = heap length = Lh.
  const float cells_per_area = (W / s) / (s * s);
  const float A = float(N) * 1.08f / cells_per_area;  // a little extra, trimmed below
  const float Lh = 2.f * (-g + std::sqrt(g * g + A));  // Lh^2/4 + g Lh - A = 0
  const float H = 0.5f * Lh, T = 4.f * D;              // heap height at the blade, blade thickness
  const float xb = Lh + T;                             // blade front
  const float Lx = xb + Lh + 2.f * D;
  Rng rng{o.seed * 0x2545F4914F6CDD1Dull + 1};

  const int nx = int(Lx / s) + 1, ny = std::max(1, int(W / s)), nz = int((H + g) / s) + 2;
  std::vector<SphereInstance> all;
  for (int i = 0; i < nx; ++i)
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j) {
        const float x = (float(i) + 0.5f + 0.3f * (rng.uniform() - 0.5f)) * s;
        const float y = (float(j) + 0.5f + ((k & 1) ? 0.25f : -0.25f) + 0.2f * (rng.uniform() - 0.5f)) * s;
        const float z = (float(k) + 0.5f + 0.2f * (rng.uniform() - 0.5f)) * s;
        const float top = x < xb ? g : H * (1.f - (x - xb) / Lh);
        if (z > top || x > xb + Lh) continue;
        const float u = rng.uniform();
        const int cls = u < 0.3f ? 0 : (u < 0.75f ? 1 : 2);
        const float r = 0.5f * D * (cls == 0 ? 0.7f : cls == 1 ? 0.95f : 1.2f);
        all.push_back({{x, std::fmod(y + W, W), z + r * 0.1f}, r, float(cls), 0});
      }
  // Trim to N, evenly (keeps the heap shape).
  if (int(all.size()) > N) {
    std::vector<SphereInstance> kept;
    kept.reserve(size_t(N));
    const double step = double(all.size()) / double(N);
    for (int i = 0; i < N; ++i) kept.push_back(all[size_t(double(i) * step)]);
    all.swap(kept);
  }
  for (size_t i = 0; i < all.size(); ++i) all[i].clump = uint32_t(i / 2);
  v.spheres = std::move(all);

  // Force chains between lattice neighbours in the heap, heavier near the blade and the base.
  const size_t nchains = size_t(o.chain_fraction * float(v.spheres.size()));
  for (size_t c = 0; c < nchains && v.spheres.size() > 1; ++c) {
    const size_t i = size_t(rng.next() % v.spheres.size());
    const size_t j = std::min(v.spheres.size() - 1, i + 1 + size_t(rng.next() % 3));
    const auto& a = v.spheres[i].centre;
    const auto& b = v.spheres[j].centre;
    const float d2 = (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]);
    if (d2 > 4.f * D * D) continue;
    const float near_blade = std::exp(-std::fabs(a[0] - xb) / (6.f * D));
    const float f = 1e-6f * (0.05f + rng.uniform()) * (0.3f + 2.f * near_blade);
    v.chains.push_back({a, b, f});
  }

  v.boxes.push_back({{xb - T, 0.f, g}, {xb, W, g + H + 6.f * D}, kSyntheticBladeColour, false});
  v.domain_lo = {0.f, 0.f, -D};
  v.domain_hi = {Lx, W, g + H + 6.f * D};
  v.boxes.push_back({v.domain_lo, v.domain_hi, {0.55f, 0.58f, 0.62f}, true});
  v.bases.push_back({0.5f * D, Lx - 0.5f * D, D, 0.5f * D, -0.5f * D, 0.f, W, {0.50f, 0.50f, 0.52f}});
  v.blade_front_x = xb;
  v.blade_edge_z = g;
  v.colour_mode = ColourMode::SizeClass;
  v.value_min = 0.f;
  v.value_max = 2.f;
  v.class_labels = {"fine", "medium", "coarse"};
  if (o.overlay) {
    char buf[96];
    v.overlay.push_back("t = 1.234 ms   t/t0 = 0.56");
    std::snprintf(buf, sizeof buf, "gap = %.1f D   speed = 0.08 m/s", double(o.gap_over_D));
    v.overlay.push_back(buf);
    std::snprintf(buf, sizeof buf, "%zu spheres", v.spheres.size());
    v.overlay.push_back(buf);
  }
  return v;
}

}  // namespace spreadlab::render
