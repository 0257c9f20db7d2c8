#include "engine/core/close_list.h"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "engine/core/model.h"
#include "engine/core/state.h"

namespace spreadlab {

bool close_list_fits(const CloseList& c, const NeighbourList& nb, size_t n_spheres) {
  return c.valid && nb.valid && c.list_build == nb.builds && c.start.size() == n_spheres + 1 &&
         nb.start.size() == n_spheres + 1 && nb.ref_pos.size() == n_spheres && c.offset.size() == n_spheres;
}

bool close_list_moved_out(const CloseList& c, double list_skin, const LargestTwo& moved) {
  // an offset (shorter than the list's skin, or the list would have been rebuilt) rounded to
  // float is off by at most 2^-24 of it per axis
  const double rounding = std::sqrt(3.0) * 0x1p-24 * list_skin;
  return std::sqrt(moved.first) + std::sqrt(moved.second) + 2 * rounding >= (1 - 1e-3) * c.skin;
}

namespace {
// Row i's close entries appended to `out`: those that hold a pair slot, and those within their
// reach plus the close skin (`range`: the interaction range plus the close skin), the distance
// as the pair rows compute it (forces.cpp far_entry).
void close_row(const State& s, size_t i, double range, double width, std::vector<uint32_t>& out) {
  const NeighbourList& nb = s.nb;
  const Vec3 pi = s.sphere_pos[i];
  const double ri = s.sphere_radius[i];
  for (uint32_t k = nb.start[i]; k < nb.start[i + 1]; ++k) {
    const uint32_t j = nb.j[k];
    Vec3 d = pi - s.sphere_pos[j];
    d.y = min_image(d.y, width);
    const double reach = ri + s.sphere_radius[j] + range;
    if (nb.slots.of[k] || norm2(d) < reach * reach) out.push_back(k);
  }
}
}  // namespace

void build_close_list(const Model& m, const State& s, CloseList& c) {
  const NeighbourList& nb = s.nb;
  const size_t n = s.n_spheres();
  const double width = m.domain.periodic_y ? m.domain.width : 0.0;
  const int t = omp_get_thread_num(), team = omp_get_num_threads();
  // thread t takes rows [i0, i1): its entries into a buffer of its own, then into place
  const size_t i0 = n * static_cast<size_t>(t) / static_cast<size_t>(team);
  const size_t i1 = n * static_cast<size_t>(t + 1) / static_cast<size_t>(team);
  static thread_local std::vector<uint32_t> found;  // kept between builds: no reallocation
  found.clear();
#pragma omp single
  {
    if (c.moved_out) {  // it lasted `life` steps: adapt the close skin
      const int64_t life = s.step - c.built_step;
      if (life < kCloseShortLife) c.fraction = std::min(kCloseFractionMax, 2 * c.fraction);
      if (life > kCloseLongLife) c.fraction = std::max(kCloseFractionMin, 0.5 * c.fraction);
      c.last_life = life;
    }
    c.skin = c.fraction * s.nb.skin;  // (the list's own: its build's, skin_tuner.h)
    c.start.assign(n + 1, 0);
    c.offset.resize(n);
    c.valid = false;
  }  // (implicit barrier)
  const double range = m.interaction_range + c.skin;
  for (size_t i = i0; i < i1; ++i) {
    const size_t before = found.size();
    close_row(s, i, range, width, found);
    c.start[i + 1] = static_cast<uint32_t>(found.size() - before);
    Vec3 d = s.sphere_pos[i] - nb.ref_pos[i];  // as World::step measures the moves
    d.y = min_image(d.y, width);
    c.offset[i] = {static_cast<float>(d.x), static_cast<float>(d.y), static_cast<float>(d.z)};
  }
#pragma omp barrier
#pragma omp single
  {
    for (size_t i = 0; i < n; ++i) c.start[i + 1] += c.start[i];
    c.k.resize(c.start[n]);
  }  // (implicit barrier)
  std::copy(found.begin(), found.end(), c.k.begin() + c.start[i0]);
#pragma omp barrier
#pragma omp single
  {
    c.list_build = nb.builds;
    c.built_step = s.step;
    c.moved_out = false;
    ++c.builds;
    // worth it when it leaves most entries out, or while its skin is still shrinking (its last
    // one lasted long: the next may leave more out)
    c.valid = static_cast<double>(c.k.size()) <= kCloseUseRatio * static_cast<double>(nb.size()) ||
              c.last_life > kCloseLongLife;
    if (c.valid) {
      c.give_ups = 0;
    } else {
      c.give_ups = std::min(c.give_ups + 1, 6);
      c.off_until_list_build = nb.builds + (int64_t{1} << (c.give_ups - 1));
    }
  }  // (implicit barrier)
}

}  // namespace spreadlab
