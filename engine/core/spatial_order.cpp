#include "engine/core/spatial_order.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <utility>

#include "engine/core/forces.h"
#include "engine/core/model.h"
#include "engine/core/state.h"

namespace spreadlab {

namespace {

// The 21 low bits of v spread to every third bit (Morton interleave of three coordinates).
uint64_t spread3(uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffull;
  v = (v | v << 16) & 0x1f0000ff0000ffull;
  v = (v | v << 8) & 0x100f00f00f00f00full;
  v = (v | v << 4) & 0x10c30c30c30c30c3ull;
  v = (v | v << 2) & 0x1249249249249249ull;
  return v;
}

template <class T>
void gather(std::vector<T>& v, const std::vector<uint32_t>& from) {
  std::vector<T> out(from.size());
  for (size_t k = 0; k < from.size(); ++k) out[k] = v[from[k]];
  v = std::move(out);
}

// The neighbour list relabelled by sphere map smap (old -> new): each pair keyed by its new
// (lower, higher) indices, rows sorted by partner as update_neighbours makes them.
void permute_list(NeighbourList& nb, const std::vector<uint32_t>& smap) {
  const size_t n = smap.size();
  if (!nb.valid || nb.start.size() != n + 1) {
    const int64_t builds = nb.builds;
    nb = NeighbourList{};
    nb.builds = builds;
    return;
  }
  const size_t m = nb.j.size();
  struct Entry {
    uint32_t a, b, k;
    bool flipped;
  };
  std::vector<Entry> e(m);
  for (size_t i = 0; i < n; ++i)
    for (uint32_t k = nb.start[i]; k < nb.start[i + 1]; ++k) {
      uint32_t a = smap[i], b = smap[nb.j[k]];
      const bool flip = a > b;
      if (flip) std::swap(a, b);
      e[k] = {a, b, k, flip};
    }
  std::sort(e.begin(), e.end(), [](const Entry& x, const Entry& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
  const std::vector<uint32_t> old_slot = nb.slots.of;
  NeighbourList out;
  out.start.assign(n + 1, 0);
  out.j.resize(m);
  out.slots = std::move(nb.slots);  // the pool stays; the entries' slots follow them
  out.slots.of.assign(m, 0u);
  out.touching.resize(m);
  const bool springs = nb.roll.size() == m && m > 0;
  out.roll.resize(springs ? m : 0);
  for (size_t q = 0; q < m; ++q) {
    const Entry& x = e[q];
    ++out.start[x.a + 1];
    out.j[q] = x.b;
    const uint32_t slot = out.slots.of[q] = old_slot[x.k];
    // the history is i's view of the pair: the partner's view has the opposite spring
    // displacement and rolling torque; bond flag and the normal model's cache are symmetric.
    // f: force on the row's sphere (this step's output, kept for views of the state); tj is
    // scratch of the force stage, recomputed before it is read. A slot belongs to one entry,
    // so it is turned round in place.
    if (x.flipped && slot) {
      out.slots.hist[slot - 1].tangential = -out.slots.hist[slot - 1].tangential;
      out.slots.f[slot - 1] = -out.slots.f[slot - 1];
    }
    if (springs) out.roll[q] = x.flipped ? -nb.roll[x.k] : nb.roll[x.k];
    out.touching[q] = nb.touching[x.k];
  }
  out.slots.compact();  // in the new entry order
  for (size_t i = 0; i < n; ++i) out.start[i + 1] += out.start[i];
  build_reverse_index(out, n);
  out.ref_pos.resize(n);
  for (size_t i = 0; i < n; ++i) out.ref_pos[smap[i]] = nb.ref_pos[i];
  if (nb.near_walls.size() == n) {  // else unknown: every sphere near
    out.near_walls.resize(n);
    for (size_t i = 0; i < n; ++i) out.near_walls[smap[i]] = nb.near_walls[i];
  }
  out.builds = nb.builds;
  out.valid = true;
  nb = std::move(out);
}

// The key's top bit, above the 63 of the Morton code: set for a clump that is not a plain
// sphere, so the plain spheres come first and the others after them, each kind along its own
// Morton curve (why: spatial_order.h).
constexpr uint64_t kGeneralBit = 1ull << 63;

}  // namespace

std::vector<uint32_t> morton_clump_order(const Model& m, const State& s, double cell) {
  const size_t nc = s.n_clumps();
  std::vector<uint32_t> order(nc);
  std::iota(order.begin(), order.end(), 0u);
  if (nc == 0 || !(cell > 0)) return order;
  const bool wrap = m.domain.periodic_y && m.domain.width > 0;
  const double W = m.domain.width;
  double lo[3] = {1e300, 1e300, 1e300};
  for (const Vec3& p : s.pos)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]);
  if (wrap) lo[1] = 0;
  std::vector<uint64_t> key(nc);
  for (size_t c = 0; c < nc; ++c) {
    Vec3 p = s.pos[c];
    if (wrap) p.y -= W * std::floor(p.y / W);
    uint64_t q[3];
    for (int a = 0; a < 3; ++a) {
      const double v = std::floor((p[a] - lo[a]) / cell);
      q[a] = static_cast<uint64_t>(std::clamp(std::isfinite(v) ? v : 0.0, 0.0, double(0x1fffff)));
    }
    key[c] = spread3(q[0]) | spread3(q[1]) << 1 | spread3(q[2]) << 2;  // 63 bits
    if (!m.types[static_cast<size_t>(s.clump_type[c])].plain_sphere()) key[c] |= kGeneralBit;
  }
  std::stable_sort(order.begin(), order.end(), [&](uint32_t x, uint32_t y) { return key[x] < key[y]; });
  return order;
}

void permute_clumps(const Model& m, State& s, const std::vector<uint32_t>& order) {
  const size_t nc = s.n_clumps(), ns = s.n_spheres();
  if (order.size() != nc) throw std::invalid_argument("permute_clumps: order has the wrong size");
  {
    std::vector<char> seen(nc, 0);
    for (uint32_t c : order)
      if (c >= nc || seen[c]++) throw std::invalid_argument("permute_clumps: order is not a permutation");
  }
  // spheres follow their clumps, in their order within the clump
  std::vector<uint32_t> sfrom;  // new sphere -> old sphere
  sfrom.reserve(ns);
  std::vector<int> first(nc + 1, 0);
  for (size_t k = 0; k < nc; ++k) {
    const uint32_t c = order[k];
    for (int q = s.clump_first_sphere[c]; q < s.clump_first_sphere[c + 1]; ++q) sfrom.push_back(static_cast<uint32_t>(q));
    first[k + 1] = static_cast<int>(sfrom.size());
  }
  std::vector<uint32_t> smap(ns);  // old sphere -> new sphere
  for (size_t q = 0; q < ns; ++q) smap[sfrom[q]] = static_cast<uint32_t>(q);

  gather(s.clump_type, order);
  gather(s.pos, order);
  gather(s.quat, order);
  gather(s.vel, order);
  gather(s.angmom, order);
  gather(s.omega, order);
  if (!s.force.empty()) {  // stored only where stores_clump_load
    gather(s.force, order);
    gather(s.torque, order);
  }
  s.clump_first_sphere = std::move(first);
  refresh_clump_contact(m, s);

  gather(s.sphere_radius, sfrom);
  gather(s.sphere_pos, sfrom);
  gather(s.sphere_offset, sfrom);
  gather(s.sphere_force, sfrom);
  gather(s.sphere_torque, sfrom);
  for (size_t k = 0; k < nc; ++k)
    for (int q = s.clump_first_sphere[k]; q < s.clump_first_sphere[k + 1]; ++q) s.sphere_clump[static_cast<size_t>(q)] = static_cast<int>(k);
  gather(s.walls.block, sfrom);  // a block follows its sphere; the pool stays as it is
  permute_list(s.nb, smap);
}

bool sort_clumps_spatially(const Model& m, State& s) {
  double rmax = 0;
  for (double r : s.sphere_radius) rmax = std::max(rmax, r);
  const std::vector<uint32_t> order = morton_clump_order(m, s, 2 * rmax);
  bool identity = true;
  for (size_t k = 0; k < order.size() && identity; ++k) identity = order[k] == k;
  if (identity) return false;
  permute_clumps(m, s, order);
  return true;
}

}  // namespace spreadlab
