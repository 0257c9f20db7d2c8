#include "engine/core/forces.h"

#include <omp.h>

#include "engine/contact/evaluate.h"
#include "engine/core/model.h"
#include "engine/core/state.h"
#include "engine/core/walls.h"

namespace spreadlab {

namespace {

// The law's evaluation: through function pointers, or inlined for a common combination.
struct GenericEval {
  const contact::Law& law;
  bool operator()(const contact::PairParams& p, const contact::Geom& g, double Rr,
                  contact::History& h, Vec3* roll, Vec3& F, Vec3& M) const {
    return contact::evaluate(law, p, g, Rr, h, F, M, roll);
  }
};
template <contact::FastKind K>
struct FastEval {
  bool operator()(const contact::PairParams& p, const contact::Geom& g, double,
                  contact::History& h, Vec3*, Vec3& F, Vec3& M) const {
    return contact::evaluate_fast<K>(p, g, h, F, M);  // no rolling model: no spring
  }
};

// The changes of pair-slot ownership one thread's rows found, for PairSlots::apply_pending.
struct RowSlotChanges {
  std::vector<PairSlots::New> take;
  std::vector<uint32_t> release;
};

// Sphere-sphere contacts of row i of the neighbour list. The force and torque on sphere i are
// summed here in row order (into sphere_force/torque[i]); the force on j (-f) is left in the
// entry's slot for the gather (and the torque on j, where it is stored). Entries that do not
// touch write nothing: their history is already clear (no slot: History{}), so a far entry
// costs one distance test. An entry that begins to touch (or to hold a bond) has no slot yet:
// its history and force go to `changes`, and apply_pending gives it one before the gather.
template <class Eval>
void pair_row(const Model& m, State& s, size_t i, double width, const Eval& eval, RowSlotChanges& changes) {
  NeighbourList& nb = s.nb;
  PairSlots& ps = nb.slots;
  const int ci = s.sphere_clump[i];
  const ClumpContactParams& ti = s.clump_contact[static_cast<size_t>(ci)];
  const double ri = s.sphere_radius[i];
  const Vec3 pi = s.sphere_pos[i];
  const double range = m.interaction_range;
  const bool springs = !nb.roll.empty();  // the law has a rolling model (World::step sizes it)
  const bool store_tj = !nb.tj.empty();   // a rolling model or Stepping::store_pair_torque
  Vec3 Fi, Ti;
  for (uint32_t k = nb.start[i]; k < nb.start[i + 1]; ++k) {
    const uint32_t j = nb.j[k];
    const double rj = s.sphere_radius[j];
    Vec3 d = pi - s.sphere_pos[j];
    d.y = min_image(d.y, width);
    const double dist2 = norm2(d), sum = ri + rj;
    const uint32_t slot = ps.of[k];  // a slot: touching or bonded
    if (dist2 >= (sum + range) * (sum + range) || dist2 <= 0) {
      if (slot) {
        nb.touching[k] = 0;
        ps.of[k] = 0;
        changes.release.push_back(slot);
        if (springs) nb.roll[k] = {};
      }
      continue;
    }
    const int cj = s.sphere_clump[j];
    const ClumpContactParams& tj = s.clump_contact[static_cast<size_t>(cj)];
    const double dist = std::sqrt(dist2);
    contact::Geom g;
    g.n = (1.0 / dist) * d;
    g.overlap = sum - dist;
    const Vec3 li = -(ri - 0.5 * g.overlap) * g.n;  // sphere i centre -> contact point
    const Vec3 lj = (rj - 0.5 * g.overlap) * g.n;   // sphere j centre (image) -> contact point
    const Vec3 vi = s.vel[ci] + cross(s.omega[ci], s.sphere_offset[i] + li);
    const Vec3 vj = s.vel[cj] + cross(s.omega[cj], s.sphere_offset[j] + lj);
    const Vec3 vr = vi - vj;
    g.vn = dot(vr, g.n);
    g.vt = vr - g.vn * g.n;
    g.w_rel = s.omega[ci] - s.omega[cj];
    g.Rstar = ri * rj / sum;
    g.mstar = ti.mass * tj.mass / (ti.mass + tj.mass);
    g.dt = m.stepping.dt;
    Vec3 F, M;
    contact::History h = slot ? ps.hist[slot - 1] : contact::History{};
    const bool act = eval(m.pair(ti.material, tj.material), g, g.Rstar, h, springs ? &nb.roll[k] : nullptr, F, M);
    nb.touching[k] = act ? 1 : 0;
    if (act) {
      Fi += F;
      Ti += cross(li, F) + M;
      if (store_tj) nb.tj[k] = cross(lj, -F) - M;  // else M == 0: recomputed in the gather
    }
    if (act || h.bonded) {  // keeps (or takes) a slot
      if (slot) {
        ps.hist[slot - 1] = h;
        if (act) ps.f[slot - 1] = F;
      } else {
        changes.take.push_back({k, h, act ? F : Vec3{}});
      }
    } else if (slot) {  // let go: its history is clear now
      ps.of[k] = 0;
      changes.release.push_back(slot);
    }
  }
  s.sphere_force[i] = Fi;
  s.sphere_torque[i] = Ti;
}

// The torque on sphere j (N m, about its centre) of the force -f that the row's sphere i exerts
// on it, for a law without rolling torque: pair_row's lever arm from the same positions in the
// same operations (the build has no contraction, -ffp-contract=off), so it is bit-identical to
// the value pair_row would have stored.
inline Vec3 torque_on_j(const State& s, uint32_t i, size_t j, double width, const Vec3& f) {
  const double ri = s.sphere_radius[i], rj = s.sphere_radius[j];
  Vec3 d = s.sphere_pos[i] - s.sphere_pos[j];
  d.y = min_image(d.y, width);
  const double dist = std::sqrt(norm2(d)), sum = ri + rj;
  const Vec3 n = (1.0 / dist) * d;
  const double overlap = sum - dist;
  const Vec3 lj = (rj - 0.5 * overlap) * n;
  return cross(lj, -f);
}

// Wall contacts of sphere i, added to its force and torque; slots not hit are freed. A sphere
// that owns no block works on `scratch` (its slots clear, as a block's are before a first
// contact). Returns what the sphere's ownership should become: Keep, Take (scratch holds slots
// in use: a block is to be handed to it) or Release (its block's last slot was freed).
enum class WallOwnership { Keep, Take, Release };

template <class Eval>
WallOwnership wall_sphere(const Model& m, State& s, size_t i, Vec3& F, Vec3& T, const Eval& eval,
                          WallSlotSet& scratch_set) {
  WallSlots& ws = s.walls;
  const bool owned = ws.block[i] != 0;
  uint32_t* keys = nullptr;
  contact::History* hists = nullptr;
  Vec3* springs = nullptr;
  if (owned) {
    const size_t at = size_t(ws.block[i] - 1) * kWallSlots;
    keys = &ws.key[at];
    hists = &ws.hist[at];
    if (ws.rolling) springs = &ws.roll[at];
  }
  bool touched = false;  // the first hit of a sphere without a block sets up its scratch slots
  bool seen[kWallSlots] = {};
  const int c = s.sphere_clump[i];
  const ClumpContactParams& ty = s.clump_contact[static_cast<size_t>(c)];
  const double r = s.sphere_radius[i];
  for_wall_hits(m, s.blade, s.sphere_pos[i], r, m.interaction_range, [&](const WallHit& w) {
    if (!keys && !touched) {
      touched = true;
      scratch_set.clear();  // (not `= WallSlotSet{}`: that trips an internal error of GCC 12 here)
      keys = scratch_set.key;
      hists = scratch_set.hist;
      if (ws.rolling) springs = scratch_set.roll;
    }
    int slot = -1, free_slot = -1;
    for (int q = 0; q < kWallSlots; ++q) {
      if (keys[q] == w.key) slot = q;
      else if (keys[q] == 0 && free_slot < 0 && !seen[q]) free_slot = q;
    }
    contact::History scratch;
    contact::History& h = slot >= 0 ? hists[slot] : (free_slot >= 0 ? hists[free_slot] : scratch);
    const int used = slot >= 0 ? slot : free_slot;
    Vec3* spring = springs && used >= 0 ? &springs[used] : nullptr;
    if (slot < 0 && free_slot >= 0) {
      h = contact::History{};
      if (spring) *spring = {};
    }
    contact::Geom g;
    g.n = w.n;
    g.overlap = w.overlap;
    const Vec3 l = -(r - 0.5 * w.overlap) * w.n;
    const Vec3 v = s.vel[c] + cross(s.omega[c], s.sphere_offset[i] + l) - w.wall_vel;
    g.vn = dot(v, g.n);
    g.vt = v - g.vn * g.n;
    g.w_rel = s.omega[c];
    g.Rstar = w.Rstar;
    g.mstar = ty.mass;
    g.dt = m.stepping.dt;
    Vec3 f, mr;
    const bool act = eval(m.pair(ty.material, w.material), g, r, h, spring, f, mr);
    if (act) {
      F += f;
      T += cross(l, f) + mr;
      if (used >= 0) {
        keys[used] = w.key;
        seen[used] = true;
      }
    } else if (used >= 0 && h.bonded) {
      keys[used] = w.key;  // a bond or bridge still holds at negative overlap
      seen[used] = true;
    }
  });
  if (!keys) return WallOwnership::Keep;  // no block, no wall near
  bool any = false;
  for (int q = 0; q < kWallSlots; ++q) {
    if (!seen[q] && keys[q] != 0) {
      keys[q] = 0;
      hists[q] = contact::History{};
      if (springs) springs[q] = {};
    }
    any = any || keys[q] != 0;
  }
  if (owned) return any ? WallOwnership::Keep : WallOwnership::Release;
  return any ? WallOwnership::Take : WallOwnership::Keep;
}

// Every thread of the team calls this: rows, the pair slots handed out by one thread, gather,
// then the changes of wall-slot ownership collected and applied by one thread.
//
// The rows are split like every other loop of the step (schedule(static): thread t takes the
// same contiguous block of spheres in the kicks, the rows and the gather), so a sphere's
// positions, forces and pair slots stay in the cache of the core that wrote them. With
// schedule(dynamic, 128) the rows went to whichever thread was free and about half of every
// stage's data crossed between the cores each step: spheres-5k on 2 threads took 131 ns per
// sphere-step against 84 with the static split (160 on 1 thread; docs/performance.md, session
// 12). The split does not change a bit (each row sums in its own order; the slots are handed
// out in entry order).
template <class Eval>
void contacts_team(const Model& m, State& s, const Eval& eval) {
  const size_t n = s.n_spheres();
  const double width = m.domain.periodic_y ? m.domain.width : 0.0;
  NeighbourList& nb = s.nb;
  {
    RowSlotChanges changes;
#pragma omp for schedule(static) nowait
    for (size_t i = 0; i < n; ++i) pair_row(m, s, i, width, eval, changes);
    if (!changes.take.empty() || !changes.release.empty()) {
#pragma omp critical(spreadlab_pair_slots)
      {
        PairSlots& ps = nb.slots;
        ps.pending_new.insert(ps.pending_new.end(), changes.take.begin(), changes.take.end());
        ps.pending_release.insert(ps.pending_release.end(), changes.release.begin(), changes.release.end());
      }
    }
  }
  // every row done; one thread hands the slots out (sorted: the layout does not depend on the
  // threads), and the gather waits for it (it reads the new contacts' forces from their slots)
#pragma omp barrier
#pragma omp single
  nb.slots.apply_pending();
  // gather: row entries (summed in pair_row, sphere is i) then transposed entries (sphere is
  // j), then walls: a fixed order whatever the thread count
  WallSlotSet scratch;
  std::vector<WallSlots::NewOwner> take;
  std::vector<uint32_t> release;
  const bool store_tj = !nb.tj.empty();  // as pair_row: stored, or recomputed here
#pragma omp for schedule(static) nowait
  for (size_t i = 0; i < n; ++i) {
    Vec3 F = s.sphere_force[i], T = s.sphere_torque[i];
    for (uint32_t q = nb.rev_start[i]; q < nb.rev_start[i + 1]; ++q) {
      const uint32_t k = nb.rev_k[q];
      if (!nb.touching[k]) continue;
      const Vec3& f = nb.force(k);
      F -= f;
      T += store_tj ? nb.tj[k] : torque_on_j(s, nb.rev_i[q], i, width, f);
    }
    switch (wall_sphere(m, s, i, F, T, eval, scratch)) {
      case WallOwnership::Keep: break;
      case WallOwnership::Take: take.push_back({static_cast<uint32_t>(i), scratch}); break;
      case WallOwnership::Release: release.push_back(static_cast<uint32_t>(i)); break;
    }
    s.sphere_force[i] = F;
    s.sphere_torque[i] = T;
  }
  // a sphere reads only its own block, so the pool may change only once every sphere is done
  WallSlots& ws = s.walls;
  if (!take.empty() || !release.empty()) {
#pragma omp critical(spreadlab_wall_slots)
    {
      ws.pending_new.insert(ws.pending_new.end(), take.begin(), take.end());
      ws.pending_release.insert(ws.pending_release.end(), release.begin(), release.end());
    }
  }
  // the barrier also completes sphere_force/torque for the sums onto clumps that follow. The
  // pool is not read again before the next barrier (World::step's clump loop ends with one), so
  // the other threads need not wait for the hand-out: one barrier per step, as before the pool
#pragma omp barrier
#pragma omp single nowait
  ws.apply_pending();  // sorts by sphere: the pool's layout does not depend on the threads
}

}  // namespace

void compute_contacts_team(const Model& m, State& s) {
  switch (contact::fast_kind(m.law)) {
    case contact::FastKind::JkrViscoMindlin:
      contacts_team(m, s, FastEval<contact::FastKind::JkrViscoMindlin>{});
      break;
    case contact::FastKind::HertzViscoMindlin:
      contacts_team(m, s, FastEval<contact::FastKind::HertzViscoMindlin>{});
      break;
    default:
      contacts_team(m, s, GenericEval{m.law});
  }
}

void compute_contacts(const Model& m, State& s) {
  if (omp_get_level() > 0) {
    compute_contacts_team(m, s);
  } else {
#pragma omp parallel
    compute_contacts_team(m, s);
  }
}

namespace {
// gravity and the spheres' contact forces: the part of the sums without body forces
ClumpLoad contact_load(const Model& m, const State& s, size_t c) {
  const double mass = s.clump_contact[c].mass;
  Vec3 F = mass * m.stepping.gravity, T;
  const int first = s.clump_first_sphere[c], last = s.clump_first_sphere[c + 1];
  if (last - first == 1) {
    const Vec3& o = s.sphere_offset[first];
    if (o.x == 0 && o.y == 0 && o.z == 0) {  // a lone sphere at the centre: no lever arm
      // cross(o, f) is +-0, and T = +0 + (+-0 + torque) equals +0 + torque bit for bit (a zero
      // torque of either sign gives +0 both ways); only an infinite force (a blow-up the
      // second half-kick reports) would make it NaN instead
      F += s.sphere_force[first];
      T += s.sphere_torque[first];
      return {F, T};
    }
  }
  for (int i = first; i < last; ++i) {
    F += s.sphere_force[i];
    T += cross(s.sphere_offset[i], s.sphere_force[i]) + s.sphere_torque[i];
  }
  return {F, T};
}
}  // namespace

ClumpLoad reduce_clump(const Model& m, State& s, size_t c) {
  ClumpLoad L = contact_load(m, s, c);
  if (!m.body_forces.empty()) {
    const body::Body b{m.types[static_cast<size_t>(s.clump_type[c])].d_v, s.vel[c], s.omega[c]};
    for (const auto& f : m.body_forces) f.fn(m.air, b, L.force, L.torque);
  }
  if (stores_clump_load(m)) {
    s.force[c] = L.force;
    s.torque[c] = L.torque;
  }
  return L;
}

void reduce_to_clumps(const Model& m, State& s) {
  const size_t nc = s.n_clumps();
#pragma omp parallel for schedule(static)
  for (size_t c = 0; c < nc; ++c) reduce_clump(m, s, c);
}

void refresh_clump_contact(const Model& m, State& s) {
  s.clump_contact.resize(s.n_clumps());
  for (size_t c = 0; c < s.n_clumps(); ++c) {
    const ClumpType& t = m.types[static_cast<size_t>(s.clump_type[c])];
    s.clump_contact[c] = {t.mass, t.material};
  }
}

ClumpLoad kick_load(const Model& m, const State& s, size_t c) {
  if (stores_clump_load(m)) return {s.force[c], s.torque[c]};
  return contact_load(m, s, c);
}

void size_clump_loads(const Model& m, State& s) {
  const size_t n = stores_clump_load(m) ? s.n_clumps() : 0;
  if (s.force.size() == n && s.torque.size() == n) return;
  if (n == 0) {
    std::vector<Vec3>().swap(s.force);
    std::vector<Vec3>().swap(s.torque);
    return;
  }
  s.force.assign(n, {});
  s.torque.assign(n, {});
  reduce_to_clumps(m, s);
}

}  // namespace spreadlab
