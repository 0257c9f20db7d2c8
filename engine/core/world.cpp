#include "engine/core/world.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "engine/core/forces.h"
#include "engine/core/integrate.h"
#include "engine/core/loop_split.h"
#include "engine/core/moves_lanes.h"
#include "engine/core/neighbours.h"
#include "engine/util/errors.h"

namespace spreadlab {

World::World(Model model) : model_(std::move(model)) {
  model_.finalize();
  state_.clump_first_sphere = {0};
}

int World::add_clump(int type, const Vec3& pos, const Quat& q, const Vec3& vel, const Vec3& omega) {
  if (type < 0 || static_cast<size_t>(type) >= model_.types.size())
    throw InputError("add_clump: unknown clump type " + std::to_string(type));
  const ClumpType& t = model_.types[static_cast<size_t>(type)];
  State& s = state_;
  const int c = static_cast<int>(s.n_clumps());
  const Quat qn = normalized(q);
  s.clump_type.push_back(type);
  s.pos.push_back(pos);
  s.quat.push_back(qn);
  s.vel.push_back(vel);
  const Vec3 wb = rotate_inv(qn, omega);
  s.angmom.push_back(rotate(qn, Vec3{t.inertia.x * wb.x, t.inertia.y * wb.y, t.inertia.z * wb.z}));
  s.omega.push_back(omega);
  for (size_t k = 0; k < t.shape.centres.size(); ++k) {
    s.sphere_clump.push_back(c);
    s.sphere_radius.push_back(t.shape.radii[k]);
    const Vec3 off = rotate(qn, t.shape.centres[k]);
    s.sphere_offset.push_back(off);
    s.sphere_pos.push_back(pos + off);
    s.sphere_force.push_back({});
    s.sphere_torque.push_back({});
    s.walls.block.push_back(0);  // no wall contact yet
  }
  s.clump_first_sphere.push_back(static_cast<int>(s.n_spheres()));
  // the new spheres are appended: the neighbour list stays valid for the old ones (and keeps
  // their contact history); prepare() rebuilds it for all
  ready_ = false;
  return c;
}

void World::prepare() {
  close_ = CloseList{};  // (a loaded list may count its builds from anywhere)
  start_skin_tuner();
  update_spheres(model_, state_);
  // a list kept from another World (another model: its walls, reach) does not say which walls
  // are near: every sphere looks at every wall until the next build (its own skin it keeps:
  // NeighbourList::skin)
  if (!update_neighbours(model_, state_, !state_.nb.valid || state_.nb.start.size() != state_.n_spheres() + 1,
                         model_.stepping.skin_tune ? skin_tuner_.skin() : 0))
    state_.nb.near_walls.clear();
  // forces of the current state for the first half-kick, without advancing the contact history
  // (tangential springs, bonds): the next step's compute_contacts does that, once
  // (the touching flags too: an entry that does not touch must keep a clear history)
  PairSlots& ps = state_.nb.slots;
  const std::vector<uint32_t> slot_of = ps.of, slot_free = ps.free;
  const std::vector<contact::History> slot_hist = ps.hist;
  const std::vector<uint8_t> touching = state_.nb.touching;
  size_rolling_springs(model_, state_);
  refresh_clump_contact(model_, state_);
  const WallSlots walls = state_.walls;
  const std::vector<Vec3> roll = state_.nb.roll;
  compute_contacts(model_, state_);
  // the slots as they were (the new contacts' go again), with this evaluation's forces
  ps.of = slot_of;
  ps.free = slot_free;
  ps.hist = slot_hist;
  ps.f.resize(slot_hist.size());
  ps.tj.resize(slot_hist.size());
  state_.nb.touching = touching;
  refill_rev_slot(state_.nb);  // the new contacts' slots are gone, the old flags back
  state_.walls = walls;
  state_.nb.roll = roll;
  size_clump_loads(model_, state_);
  reduce_to_clumps(model_, state_);
  ready_ = true;
}

void World::start_skin_tuner() {
  const double skin = model_.stepping.skin;
  if (model_.stepping.skin_tune && !skin_tuner_.started()) skin_tuner_.start(skin, skin / 8, 4 * skin);
}

double World::skin_for_build() {
  return model_.stepping.skin_tune ? skin_tuner_.at_build() : model_.stepping.skin;
}

void World::set_ready() {
  close_ = CloseList{};
  start_skin_tuner();
  state_.nb.near_walls.clear();  // as in prepare: perhaps another model's
  refresh_clump_contact(model_, state_);
  size_clump_loads(model_, state_);
  ready_ = true;
}

// One parallel region per phase (not one per stage): the first half-kick, drift and sphere
// positions with the two largest moves since the last build and since the close list's (one
// loop over clumps); then, when those sum to the skin (list_may_miss_pairs), the neighbour
// rebuild; then the close list's build where it is due (close_list.h), the contacts, the sums onto
// clumps, the second half-kick and the blow-up check (one region: pair rows, gather, one loop
// over clumps). Each loop gives each thread a contiguous range, cut by the threads' measured
// times (StepSplits, loop_split.h): the cuts, like fusing the loops, change no result. The
// gather and the clump loop after it share one cut, so no barrier stands between them.
// Small systems (below Stepping::parallel_min_spheres) run on one thread: a barrier costs more
// than their work.
void World::step() {
  apply_commands();
  if (!ready_) prepare();
  const Model& m = model_;
  State& s = state_;
  const double t_step = m.stepping.skin_tune ? loop_clock() : 0;  // s (the skin's tuner)
  move_geometry(m, s);  // the blade only; the first half-kick does not read it
  const size_t nc = s.n_clumps(), ns = s.n_spheres();
  const bool par = ns >= static_cast<size_t>(std::max(0, m.stepping.parallel_min_spheres));
  const NeighbourList& nb = s.nb;
  const bool check_moves = nb.valid && nb.ref_pos.size() == ns;
  const double width = m.domain.periodic_y ? m.domain.width : 0.0;
  const int team = par ? omp_get_max_threads() : 1;
  const bool balance = m.stepping.balance_threads;
  // every clump a plain sphere (a sphere bed): eight at a time in the half-kicks (asked of a
  // bed of clumps, where eight plain spheres in a row are rare, each quad and pair would pay
  // the question)
  const bool plain_bed = !m.compound_types && m.body_forces.empty();
  const size_t quads = (nc + 3) / 4, pairs = (nc + 1) / 2, blocks = (ns + kPairRowBlock - 1) / kPairRowBlock;
  splits_.first_half.prepare(quads, team, balance);
  LargestTwo moved;  // the two largest squared moves since the last build (m^2)
  LargestTwo moved_close;  // the same since the close list's build
  const bool check_close = check_moves && m.stepping.close_list && close_list_fits(close_, nb, ns);
#pragma omp parallel if (par) reduction(largest_two : moved, moved_close)
  {
    const int t = omp_get_thread_num();
    const double t0 = loop_clock();
    const auto [p0, p1] = splits_.first_half.range(t, omp_get_num_threads(), quads);
    MovesLanes moved_lanes;  // eight spheres' moves at a time (AVX-512), merged into moved below
    const CloseList* close = check_close ? &close_ : nullptr;
    auto add_move = [&](size_t i) {
      Vec3 d = s.sphere_pos[i] - nb.ref_pos[i];
      d.y = min_image(d.y, width);
      moved.add(norm2(d));
      if (check_close) moved_close.add(close_move2(d, close_.offset[i]));
    };
    auto add_moves = [&](size_t c0, size_t c1) {  // of the spheres of clumps c0 .. c1 - 1
      if (!check_moves) return;
      size_t i = static_cast<size_t>(s.clump_first_sphere[c0]);
      const size_t i1 = static_cast<size_t>(s.clump_first_sphere[c1]);
      for (; i + 8 <= i1; i += 8)
        if (!add_moves_oct(moved_lanes, s, i, width, close))
          for (size_t k = i; k < i + 8; ++k) add_move(k);
      for (; i < i1; ++i) add_move(i);
    };
    if (!plain_bed && cpu_has_avx512()) {  // a bed of clumps: the general ones gathered into octs
      const size_t a1 = std::min(4 * p1, nc);
      for (size_t a = 4 * p0; a < a1; a += kFirstHalfGathered) {
        const size_t b = std::min(a + kFirstHalfGathered, a1);
        first_half_clumps_gathered(m, s, a, b);
        for (size_t c = a; c < b; c += 4) spheres_clumps(m, s, c, std::min(c + 4, b));
        add_moves(a, b);
      }
    } else {
      for (size_t p = p0; p < p1; ++p) {  // clumps four at a time (first_half_clump_quad)
        size_t c0 = 4 * p, c1 = std::min(c0 + 4, nc);
        const bool two = p + 1 < p1 && c0 + 8 <= nc;  // two quads at once (AVX-512)
        if (two && plain_bed && first_half_plain_sphere_oct(m, s, c0)) {
          c1 = c0 + 8;  // done: the kick and drift of eight plain spheres (first: sphere beds ask no more)
          ++p;
        } else if (first_half_plain_spheres(m, s, c0, c1)) {
          // done: four or fewer
        } else if (two && first_half_clump_oct(m, s, c0)) {
          c1 = c0 + 8;
          ++p;
          spheres_clumps(m, s, c0, c1);
        } else {
          first_half_clumps(m, s, c0, c1);
          spheres_clumps(m, s, c0, c1);
        }
        add_moves(c0, c1);
      }
    }
    moved_lanes.merge_into(moved, moved_close);
    splits_.first_half.add_time(t, loop_clock() - t0);
  }
  // (a list whose skin is not known, read from an older file, is rebuilt: list_may_miss_pairs
  // with a skin of 0)
  if (!check_moves || list_may_miss_pairs(moved, nb.skin)) update_neighbours(m, s, true, skin_for_build());
  if (!check_close || !close_list_fits(close_, nb, ns)) {
    close_.valid = false;  // another list (rebuilt, resized) or none yet
  } else if (close_list_moved_out(close_, nb.skin, moved_close)) {
    close_.valid = false;
    close_.moved_out = true;
  }
  const bool build_close = m.stepping.close_list && !close_.valid && close_list_wanted(close_, nb);
  size_rolling_springs(m, s);
  long bad = -1;
  const double vmax2 = m.stepping.max_speed * m.stepping.max_speed;
  splits_.rows.prepare(blocks, team, balance);
  splits_.gather_second_half.prepare(pairs, team, balance);
#pragma omp parallel if (par) reduction(max : bad)
  {
    if (build_close) build_close_list(m, s, close_);  // the team shares both
    compute_contacts(m, s, &splits_, &close_);
    const int t = omp_get_thread_num();
    const double t0 = loop_clock();
    const auto [p0, p1] = splits_.gather_second_half.range(t, omp_get_num_threads(), pairs);  // (the gather's)
    for (size_t p = p0; p < p1; ++p) {  // two at a time (second_half_clump_pair)
      const size_t c0 = 2 * p, c1 = std::min(c0 + 2, nc);
      if (plain_bed && p + 3 < p1 && c0 + 8 <= nc && second_half_plain_sphere_oct(m, s, c0, vmax2, bad)) {
        p += 3;  // done: eight plain spheres' sums and kicks and their blow-up test (AVX-512)
        continue;
      }
      if (second_half_plain_spheres(m, s, c0, c1)) {
        // done: the sums and the kick of plain spheres
      } else if (c1 - c0 == 2) {
        const ClumpLoad l0 = reduce_clump(m, s, c0), l1 = reduce_clump(m, s, c0 + 1);
        second_half_clump_pair(m, s, c0, l0, l1);
      } else {
        second_half_clump(m, s, c0, reduce_clump(m, s, c0));
      }
      for (size_t c = c0; c < c1; ++c) {
        const double v2 = norm2(s.vel[c]);
        if (!(v2 <= vmax2) || !std::isfinite(s.pos[c].x + s.pos[c].y + s.pos[c].z))
          bad = std::max(bad, static_cast<long>(c));
      }
    }
    splits_.gather_second_half.add_time(t, loop_clock() - t0);
  }
  s.walls.apply_pending();  // (compute_contacts left it to the end of the region)
  s.time += m.stepping.dt;
  ++s.step;
  if (m.stepping.skin_tune) skin_tuner_.add_step(loop_clock() - t_step);
  steps_over_ = bad >= 0 ? steps_over_ + 1 : 0;
  if (bad >= 0) check_state(m, s, steps_over_);  // throws BlowUpError naming the clump where it is one
}

void size_rolling_springs(const Model& m, State& s) {
  // a state made or loaded under a law without rolling gets clear springs; one with springs
  // stepped by a law without rolling drops them (they would stay zero)
  const size_t entries = m.law.rolling ? s.nb.size() : 0, walls = m.law.rolling ? s.walls.key.size() : 0;
  auto fit = [](std::vector<Vec3>& v, size_t n) {
    if (v.size() == n) return;
    if (n == 0) std::vector<Vec3>().swap(v);  // release the memory too (a v2 file had springs)
    else v.assign(n, {});
  };
  fit(s.nb.roll, entries);
  s.walls.rolling = m.law.rolling != nullptr;
  fit(s.walls.roll, walls);
}

void World::run(int64_t steps) {
  for (int64_t i = 0; i < steps; ++i) step();
}

void World::post_blade_gap(double z_edge) {
  std::lock_guard<std::mutex> lock(cmd_mutex_);
  cmds_.push_back({Command::Gap, z_edge});
  has_cmds_ = true;
}

void World::post_blade_speed(double speed) {
  std::lock_guard<std::mutex> lock(cmd_mutex_);
  cmds_.push_back({Command::Speed, speed});
  has_cmds_ = true;
}

void World::apply_commands() {
  if (!has_cmds_.load(std::memory_order_acquire)) return;
  std::lock_guard<std::mutex> lock(cmd_mutex_);
  for (const Command& c : cmds_) {
    if (c.kind == Command::Gap) state_.blade.target_z_edge = c.value;
    else state_.blade.speed = c.value;
  }
  cmds_.clear();
  has_cmds_ = false;
}

void move_geometry(const Model& m, State& s) {
  if (!m.blade.enabled) return;
  const double dt = m.stepping.dt;
  BladeState& b = s.blade;
  b.x_front += b.speed * dt;
  const double dz = b.target_z_edge - b.z_edge, step = b.lift_speed * dt;
  if (dz == 0) {
    b.vz = 0;
  } else if (std::abs(dz) <= step) {
    b.z_edge = b.target_z_edge;
    b.vz = dz / dt;
  } else {
    b.vz = dz > 0 ? b.lift_speed : -b.lift_speed;
    b.z_edge += b.vz * dt;
  }
}

void check_state(const Model& m, const State& s, int64_t steps_over) {
  const double vmax = m.stepping.max_speed, vhard = kHardSpeedFactor * vmax;
  const bool lasted = steps_over >= kOverSpeedSteps;
  const size_t nc = s.n_clumps();
  long bad = -1;  // the last clump that is not finite, over the hard limit, or over the limit once it has lasted
#pragma omp parallel for schedule(static) reduction(max : bad)
  for (size_t c = 0; c < nc; ++c) {
    const double v2 = norm2(s.vel[c]);
    const bool finite = std::isfinite(v2) && std::isfinite(s.pos[c].x + s.pos[c].y + s.pos[c].z);
    if (!finite || !(v2 <= vhard * vhard) || (lasted && !(v2 <= vmax * vmax))) bad = std::max(bad, static_cast<long>(c));
  }
  if (bad < 0) return;  // an excursion over the limit that has not lasted (kOverSpeedSteps)
  const size_t c = static_cast<size_t>(bad);
  const double v = std::sqrt(norm2(s.vel[c]));
  char why[128];
  if (!std::isfinite(v + s.pos[c].x + s.pos[c].y + s.pos[c].z)) std::snprintf(why, sizeof why, "not finite");
  else if (!(v <= vhard)) std::snprintf(why, sizeof why, "over %.3g times the limit %.4g m/s", kHardSpeedFactor, vmax);
  else std::snprintf(why, sizeof why, "over the limit %.4g m/s for %lld steps in a row", vmax, static_cast<long long>(steps_over));
  char buf[640];
  std::snprintf(buf, sizeof buf,
                "blow-up at step %lld (t = %.6g s): clump %zu at (%.4g, %.4g, %.4g) m has speed "
                "%.4g m/s (%s; run.max_speed_over_U sets the limit); hint: dt = %.3g s is too large or the overlap at "
                "insertion was too deep: lower run.dt_factor (Rayleigh time %.3g s)",
                static_cast<long long>(s.step), s.time, c, s.pos[c].x, s.pos[c].y, s.pos[c].z, v, why,
                m.stepping.dt, rayleigh_time(m));
  throw BlowUpError(buf);
}

}  // namespace spreadlab
