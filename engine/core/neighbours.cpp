#include "engine/core/neighbours.h"

#include <algorithm>
#include <cmath>

#include "engine/core/model.h"
#include "engine/core/state.h"
#include "engine/core/walls.h"

namespace spreadlab {

namespace {

// Uniform cell grid over the spheres' bounding box (y: the periodic width when periodic).
struct Grid {
  double lo[3], inv[3];
  int n[3];
  bool wrap_y;
  double width;
  std::vector<uint32_t> cell_start, items;  // counting-sorted sphere indices per cell (ascending in each)
  // the items' position, radius and clump in the same order: a cell's candidates are read in
  // sequence, not gathered from the sphere arrays
  std::vector<Vec3> pos;
  std::vector<double> radius;
  std::vector<int> clump;
  double rmax = 0;  // m, the largest radius

  // p's distances (m) to the lower and upper faces of its cell along `axis` (0 where p lies
  // beyond that face: a clamped coordinate), so to the boxes of the cells below and above
  void face_gaps(int axis, double v, int c, double& below, double& above) const {
    const double f = (v - lo[axis]) * inv[axis] - c;  // p's place in its cell, 0 .. 1
    below = std::max(0.0, f) / inv[axis];
    above = std::max(0.0, 1.0 - f) / inv[axis];
  }

  int coord(int axis, double v) const {
    int c = static_cast<int>(std::floor((v - lo[axis]) * inv[axis]));
    return std::clamp(c, 0, n[axis] - 1);
  }
  double wrapped_y(double y) const { return wrap_y ? y - width * std::floor(y / width) : y; }
  int cell_y(double y) const { return coord(1, wrapped_y(y)); }
  size_t index(int cx, int cy, int cz) const {
    return (static_cast<size_t>(cz) * n[1] + cy) * n[0] + cx;
  }
};

Grid make_grid(const State& s, double cell, double width, size_t ncells_cap) {
  Grid g;
  g.wrap_y = width > 0;
  g.width = width;
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (const Vec3& p : s.sphere_pos)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  if (g.wrap_y) {
    lo[1] = 0;
    hi[1] = width;
  }
  for (;;) {
    size_t total = 1;
    for (int a = 0; a < 3; ++a) {
      g.lo[a] = lo[a];
      int n;
      if (a == 1 && g.wrap_y) {
        n = static_cast<int>(std::floor(width / cell));
        if (n < 3) n = 1;  // a 3-cell periodic stencil needs >= 3 distinct cells
        g.inv[a] = n / width;
      } else {
        n = static_cast<int>(std::floor((hi[a] - lo[a]) / cell)) + 1;
        g.inv[a] = 1.0 / cell;
      }
      g.n[a] = n;
      total *= static_cast<size_t>(n);
    }
    if (total <= ncells_cap) break;
    cell *= 1.5;  // a few runaway spheres must not blow up the grid
  }
  const size_t ncell = static_cast<size_t>(g.n[0]) * g.n[1] * g.n[2];
  std::vector<uint32_t> cid(s.n_spheres());
  g.cell_start.assign(ncell + 1, 0);
  for (size_t i = 0; i < s.n_spheres(); ++i) {
    const Vec3& p = s.sphere_pos[i];
    cid[i] = static_cast<uint32_t>(g.index(g.coord(0, p.x), g.cell_y(p.y), g.coord(2, p.z)));
    ++g.cell_start[cid[i] + 1];
  }
  for (size_t c = 0; c < ncell; ++c) g.cell_start[c + 1] += g.cell_start[c];
  g.items.resize(s.n_spheres());
  std::vector<uint32_t> fill(g.cell_start.begin(), g.cell_start.end() - 1);
  for (size_t i = 0; i < s.n_spheres(); ++i) g.items[fill[cid[i]]++] = static_cast<uint32_t>(i);
  g.pos.resize(s.n_spheres());
  g.radius.resize(s.n_spheres());
  g.clump.resize(s.n_spheres());
  for (size_t k = 0; k < g.items.size(); ++k) {
    const uint32_t i = g.items[k];
    g.pos[k] = s.sphere_pos[i];
    g.radius[k] = s.sphere_radius[i];
    g.clump[k] = s.sphere_clump[i];
    g.rmax = std::max(g.rmax, g.radius[k]);
  }
  return g;
}

// Calls f(j) for every sphere j > i of another clump within the cutoff of i (in no fixed order:
// update_neighbours sorts each row). A cell's items ascend, so its candidates j > i are read
// from its end down to the first j <= i: half of the pairs are not looked at twice.
// A cell of the 3^3 stencil whose box lies wholly beyond i's reach (ri + the largest radius +
// extra, from p's distances to its own cell's faces) is not looked at: its spheres would all
// fail the cutoff test. The cells are sized for the largest spheres, so a small sphere's reach
// covers about ten of the 27 (session 23). The reach has a margin of 1e-9 cell sizes for the
// rounding of the binning (~1e-16 of the domain's size): the same candidates pass.
template <class F>
void for_candidates(const Grid& g, const State& s, double extra, double width, size_t i, F&& f) {
  const Vec3& p = s.sphere_pos[i];
  const double ri = s.sphere_radius[i];
  const int ci = s.sphere_clump[i];
  const double yw = g.wrapped_y(p.y);
  const int cx = g.coord(0, p.x), cy = g.coord(1, yw), cz = g.coord(2, p.z);
  const int ylo = g.n[1] == 1 ? 0 : -1, yhi = g.n[1] == 1 ? 0 : 1;
  double gap[3][3];  // per axis: the squared distance to the cells at -1, 0, +1 (m^2)
  const double v[3] = {p.x, yw, p.z};
  const int own[3] = {cx, cy, cz};  // p's cell
  for (int a = 0; a < 3; ++a) {
    double below, above;
    g.face_gaps(a, v[a], own[a], below, above);
    gap[a][0] = below * below, gap[a][1] = 0, gap[a][2] = above * above;
  }
  const double reach = ri + g.rmax + extra + 1e-9 / g.inv[0], reach2 = reach * reach;
  for (int dz = -1; dz <= 1; ++dz) {
    const int z = cz + dz;
    if (z < 0 || z >= g.n[2]) continue;
    const double gz = gap[2][dz + 1];
    if (gz >= reach2) continue;
    for (int dy = ylo; dy <= yhi; ++dy) {
      int y = cy + dy;
      if (g.wrap_y) {
        y = (y + g.n[1]) % g.n[1];
      } else if (y < 0 || y >= g.n[1]) {
        continue;
      }
      const double gzy = gz + gap[1][dy + 1];
      if (gzy >= reach2) continue;
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = cx + dx;
        if (x < 0 || x >= g.n[0]) continue;
        if (gzy + gap[0][dx + 1] >= reach2) continue;
        const size_t c = g.index(x, y, z);
        for (uint32_t k = g.cell_start[c + 1]; k-- > g.cell_start[c];) {
          const uint32_t j = g.items[k];
          if (j <= i) break;
          if (g.clump[k] == ci) continue;
          Vec3 d = p - g.pos[k];
          d.y = min_image(d.y, width);
          const double cut = ri + g.radius[k] + extra;
          if (norm2(d) < cut * cut) f(j);
        }
      }
    }
  }
}

}  // namespace

void refill_rev_slot(NeighbourList& nb) {
  const size_t m = nb.j.size();
  nb.rev_slot.assign(m, 0u);
  // flags or slots not yet sized to the list: none touches
  if (nb.touching.size() != m || nb.slots.of.size() != m || nb.rev_of.size() != m) return;
  for (size_t k = 0; k < m; ++k)
    if (nb.touching[k]) nb.rev_slot[nb.rev_of[k]] = nb.slots.of[k];
}

void build_reverse_index(NeighbourList& nb, size_t n) {
  // entries in increasing k for every sphere: a fixed gather order
  const size_t m = nb.j.size();
  nb.rev_start.assign(n + 1, 0);
  for (size_t k = 0; k < m; ++k) ++nb.rev_start[nb.j[k] + 1];
  for (size_t i = 0; i < n; ++i) nb.rev_start[i + 1] += nb.rev_start[i];
  nb.rev_k.resize(m);
  nb.rev_of.resize(m);
  std::vector<uint32_t> fill(nb.rev_start.begin(), nb.rev_start.end() - 1);
  for (size_t i = 0; i < n; ++i)
    for (uint32_t k = nb.start[i]; k < nb.start[i + 1]; ++k) {
      const uint32_t q = fill[nb.j[k]]++;
      nb.rev_k[q] = k;
      nb.rev_of[k] = q;
    }
  refill_rev_slot(nb);  // (sizes rev_slot)
}

bool update_neighbours(const Model& model, State& s, bool force_rebuild, double skin) {
  NeighbourList& nb = s.nb;
  const size_t n = s.n_spheres();
  if (skin <= 0) skin = model.stepping.skin;
  const double width = model.domain.periodic_y ? model.domain.width : 0.0;
  if (!force_rebuild && nb.valid && nb.ref_pos.size() == n && nb.skin > 0) {
    LargestTwo moved;
#pragma omp parallel for reduction(largest_two : moved) schedule(static)
    for (size_t i = 0; i < n; ++i) {
      Vec3 d = s.sphere_pos[i] - nb.ref_pos[i];
      d.y = min_image(d.y, width);
      moved.add(norm2(d));
    }
    if (!list_may_miss_pairs(moved, nb.skin)) return false;
  }

  double rmax = 0;
  for (double r : s.sphere_radius) rmax = std::max(rmax, r);
  const double extra = model.interaction_range + skin;
  const Grid g = make_grid(s, 2 * rmax + extra, width, 8 * n + 64);

  // One search per sphere (it was two: a counting pass, then the same search again to fill).
  // Each thread collects the candidates of its rows, row after row, into a buffer of its own;
  // once every row's length is known the rows' starts are summed, and each thread copies its
  // rows into place, sorts them and carries the history over from the old row (both sorted by
  // j). Both loops are schedule(static, 256), so a thread meets its rows in the second loop in
  // the order it found them in the first; the list is the same whatever the thread count.
  std::vector<uint32_t> start(n + 1, 0);
  std::vector<uint32_t> jj, slot;  // slot: the old entries' slots (the pool stays)
  std::vector<uint8_t> touching;
  const bool springs = model.law.rolling != nullptr;
  const bool old_springs = springs && nb.roll.size() == nb.j.size();
  std::vector<Vec3> roll;
  // the old list is reused when its spheres are a prefix of the current ones (same count, or
  // clumps appended by World::add_clump, which keeps the indices of the spheres already there)
  const bool have_old = nb.valid && !nb.start.empty() && nb.start.size() <= n + 1;
  const size_t n_old = have_old ? nb.start.size() - 1 : 0;
#pragma omp parallel
  {
    static thread_local std::vector<uint32_t> found;  // kept between builds: no reallocation
    found.clear();
#pragma omp for schedule(static, 256)
    for (size_t i = 0; i < n; ++i) {
      const size_t before = found.size();
      for_candidates(g, s, extra, width, i, [&](uint32_t j) { found.push_back(j); });
      start[i + 1] = static_cast<uint32_t>(found.size() - before);
    }
#pragma omp single
    {
      for (size_t i = 0; i < n; ++i) start[i + 1] += start[i];
      jj.resize(start[n]);
      slot.assign(start[n], 0u);
      touching.assign(start[n], 0);
      if (springs) roll.assign(start[n], {});
    }
    size_t pos = 0;
#pragma omp for schedule(static, 256)
    for (size_t i = 0; i < n; ++i) {
      const uint32_t b = start[i], e = start[i + 1];
      std::copy(found.begin() + static_cast<std::ptrdiff_t>(pos), found.begin() + static_cast<std::ptrdiff_t>(pos + (e - b)),
                jj.begin() + b);
      pos += e - b;
      std::sort(jj.begin() + b, jj.begin() + e);
      if (i >= n_old) continue;
      uint32_t o = nb.start[i];
      const uint32_t oe = nb.start[i + 1];
      for (uint32_t k = b; k < e && o < oe; ++k) {
        while (o < oe && nb.j[o] < jj[k]) ++o;
        if (o < oe && nb.j[o] == jj[k]) {
          slot[k] = nb.slots.of[o];  // an entry without a slot has History{}
          if (old_springs) roll[k] = nb.roll[o];
          touching[k] = nb.touching[o];
        }
      }
    }
  }
  nb.start = std::move(start);
  nb.j = std::move(jj);
  nb.slots.of = std::move(slot);
  nb.slots.compact();  // the slots of dropped entries (none touch) go; the rest in entry order
  nb.touching = std::move(touching);
  nb.roll = std::move(roll);
  build_reverse_index(nb, n);
  nb.ref_pos = s.sphere_pos;
  nb.skin = skin;
  nb.near_walls.resize(n);
  nb.blade_x_at_build = s.blade.x_front;
  nb.blade_z_at_build = s.blade.z_edge;
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; ++i)
    nb.near_walls[i] = walls_near(model, s.blade, s.sphere_pos[i], s.sphere_radius[i], model.interaction_range, skin, 2 * skin);
  nb.valid = true;
  ++nb.builds;
  return true;
}

}  // namespace spreadlab
