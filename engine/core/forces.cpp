#include "engine/core/forces.h"

#include <omp.h>

#include <algorithm>
#include <type_traits>

#include "engine/contact/evaluate.h"
#include "engine/contact/kernels_lanes.h"
#include "engine/core/close_list.h"
#include "engine/core/integrate.h"
#include "engine/core/loop_split.h"
#include "engine/core/model.h"
#include "engine/core/pair_geom.h"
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

// The entries the rows test: those of the close list (close_list.h) where it is valid, or
// every entry of each row. q runs over [begin(i), end(i)); at(q) is the list entry.
struct RowEntries {
  const uint32_t* start;  // per row (n + 1)
  const uint32_t* k;      // the close list's entries; nullptr: q is the entry itself
  RowEntries(const NeighbourList& nb, const CloseList* c)
      : start(c && c->valid ? c->start.data() : nb.start.data()), k(c && c->valid ? c->k.data() : nullptr) {}
  uint32_t begin(size_t i) const { return start[i]; }
  uint32_t end(size_t i) const { return start[i + 1]; }
  uint32_t at(uint32_t q) const { return k ? k[q] : q; }
};

// A list entry: sphere i of the row, its partner j, the minimum-image d = pos_i - pos_j (m),
// |d|^2, and its pair slot (0: none).
struct Entry {
  uint32_t k, i, j, slot;
  Vec3 d;
  double dist2;
};

// What a near entry's contact gave: the force on i (N), the torque on i to sum in the row
// (cross(li, F) + M), the torque on j (cross(lj, -F) - M), the new history, and whether it acts.
struct EntryResult {
  Vec3 F, torque_i, tj;
  contact::History h;
  bool act = false;
};

// Whether an entry at squared distance dist2 (m^2) of radii summing to `sum` is beyond its reach
// (or coincident): then it acts not at all.
inline bool beyond_reach(double dist2, double sum, double range) {
  return (dist2 >= (sum + range) * (sum + range)) | (dist2 <= 0);
}
// A far entry k that holds `slot` (its contact or bond ended) gives it up. (Without a slot it
// did not touch: its rev_slot is clear already.)
inline void release_entry(NeighbourList& nb, uint32_t k, uint32_t slot, bool springs, RowSlotChanges& changes) {
  if (nb.touching[k]) {  // (a bond's slot without a contact: its rev_slot is clear too)
    nb.rev_slot[nb.rev_of[k]] = 0;
    nb.touching[k] = 0;
  }
  nb.slots.of[k] = 0;
  changes.release.push_back(slot);
  if (springs) nb.roll[k] = {};
}

// The distance test of entry k of row i (centre pi, radius ri): fills e (its partner, the
// minimum-image d, |d|^2 and its slot: touching or bonded) and returns whether it is beyond
// reach (or coincident). Without a branch on the outcome (pair_rows_lanes writes every entry).
inline bool entry_is_far(const State& s, size_t i, uint32_t k, const Vec3& pi, double ri, double range,
                         double width, const NeighbourList& nb, Entry& e) {
  const uint32_t j = nb.j[k];
  const double rj = s.sphere_radius[j];
  Vec3 d = pi - s.sphere_pos[j];
  d.y = min_image(d.y, width);
  const double dist2 = norm2(d), sum = ri + rj;
  e = {k, static_cast<uint32_t>(i), j, nb.slots.of[k], d, dist2};
  return beyond_reach(dist2, sum, range);
}

// The entry's distance test: beyond reach (or coincident), it frees its slot and is done.
// Returns true for such a far entry; otherwise e is filled for the contact.
inline bool far_entry(const State& s, size_t i, uint32_t k, const Vec3& pi, double ri, double range, double width,
                      bool springs, NeighbourList& nb, RowSlotChanges& changes, Entry& e) {
  const bool far = entry_is_far(s, i, k, pi, ri, range, width, nb, e);
  if (far && e.slot) release_entry(nb, k, e.slot, springs, changes);
  return far;
}

inline PairSide side_of(const State& s, size_t sphere, int clump) {
  const size_t c = static_cast<size_t>(clump);
  return {s.vel[c], s.omega[c], s.sphere_offset[sphere], s.sphere_radius[sphere], s.clump_contact[c].mass};
}

// The contact of a near entry by the law's scalar path.
template <class Eval>
inline void near_entry(const Model& m, NeighbourList& nb, const State& s, const Entry& e, bool springs,
                       const Eval& eval, EntryResult& r) {
  const int ci = s.sphere_clump[e.i], cj = s.sphere_clump[e.j];
  const ClumpContactParams& ti = s.clump_contact[static_cast<size_t>(ci)];
  const ClumpContactParams& tj = s.clump_contact[static_cast<size_t>(cj)];
  Vec3 li, lj;
  const contact::Geom g = pair_geom(e.d, e.dist2, side_of(s, e.i, ci), side_of(s, e.j, cj), m.stepping.dt, li, lj);
  Vec3 M;
  r.h = e.slot ? nb.slots.hist[e.slot - 1] : contact::History{};
  r.act = eval(m.pair(ti.material, tj.material), g, g.Rstar, r.h, springs ? &nb.roll[e.k] : nullptr, r.F, M);
  if (r.act) {
    r.torque_i = cross(li, r.F) + M;
    r.tj = cross(lj, -r.F) - M;
  }
}

// A near entry's result into the row's sums (in entry order) and its slot. Always inlined: GCC
// 12 left it out of line in pair_rows_lanes once its store_tj argument went (session 23: 1.7 %
// of the demo in the call, the rows slower).
__attribute__((always_inline)) inline void apply_entry(NeighbourList& nb, const Entry& e, const EntryResult& r,
                                                       Vec3& Fi, Vec3& Ti, RowSlotChanges& changes) {
  PairSlots& ps = nb.slots;
  // the gather's index changes only where the entry begins or stops touching (between steps it
  // holds touching ? slot : 0, NeighbourList::rev_slot): a write for every near entry was a
  // store to a line of the partner's part of the transposed index, one cache line per contact
  if (nb.touching[e.k] != static_cast<uint8_t>(r.act)) {
    nb.touching[e.k] = r.act ? 1 : 0;
    nb.rev_slot[nb.rev_of[e.k]] = r.act ? e.slot : 0;  // a new contact's: once it has a slot
  }
  if (r.act) {
    Fi += r.F;
    Ti += r.torque_i;
  }
  if (r.act || r.h.bonded) {  // keeps (or takes) a slot
    if (e.slot) {
      ps.hist[e.slot - 1] = r.h;
      if (r.act) {
        ps.f[e.slot - 1] = r.F;
        ps.tj[e.slot - 1] = r.tj;
      }
    } else {
      changes.take.push_back({e.k, r.h, r.act ? r.F : Vec3{}, r.act ? r.tj : Vec3{}});
    }
  } else if (e.slot) {  // let go: its history is clear now
    ps.of[e.k] = 0;
    changes.release.push_back(e.slot);
  }
}

// Sphere-sphere contacts of row i of the neighbour list. The force and torque on sphere i are
// summed here in row order (into sphere_force/torque[i]); the force on j (-f) and the torque on
// j (with the rolling torque's -M) are left in the entry's slot for the gather. Entries that do
// not touch write nothing: their history is already clear (no slot: History{}), so a far entry
// costs one distance test. An entry that begins to touch (or to hold a bond) has no slot yet:
// its history and force go to `changes`, and apply_pending gives it one before the gather.
template <class Eval>
void pair_row(const Model& m, State& s, size_t i, double width, const RowEntries& rows, const Eval& eval,
              RowSlotChanges& changes) {
  NeighbourList& nb = s.nb;
  const double ri = s.sphere_radius[i];
  const Vec3 pi = s.sphere_pos[i];
  const double range = m.interaction_range;
  const bool springs = !nb.roll.empty();  // the law has a rolling model (World::step sizes it)
  Vec3 Fi, Ti;
  for (uint32_t q = rows.begin(i); q < rows.end(i); ++q) {
    Entry e;
    if (far_entry(s, i, rows.at(q), pi, ri, range, width, springs, nb, changes, e)) continue;
    EntryResult r;
    near_entry(m, nb, s, e, springs, eval, r);
    apply_entry(nb, e, r, Fi, Ti, changes);
  }
  s.sphere_force[i] = Fi;
  s.sphere_torque[i] = Ti;
}

// The owner i of every entry q in [start[i0], start[i1]) of a CSR index (row i holds [start[i],
// start[i + 1])): owner[q - start[i0]] (sized one longer). For loops over a block's entries
// that should not branch at each row's end (1.5 entries a row in the paper's full case: most
// rows' loop exits were mispredicted, session 29): a mark at each row's start, summed (an empty
// row's mark falls on the next row's start, which is then passed over).
inline void entry_owners(const uint32_t* start, size_t i0, size_t i1, std::vector<uint32_t>& owner) {
  const uint32_t q0 = start[i0], count = start[i1] - q0;
  owner.assign(count + 1, 0);
  for (size_t i = i0; i < i1; ++i) ++owner[start[i] - q0];
  for (uint32_t q = 0, r = static_cast<uint32_t>(i0) - 1; q < count; ++q) owner[q] = r += owner[q];
}

// The near entries of a block of rows, and their contacts' results.
struct NearEntries {
  std::vector<Entry> e;           // e[0 .. n): the near entries (sized for every entry of the block)
  size_t n = 0;
  std::vector<EntryResult> r;
  std::vector<uint32_t> row_of;   // per entry of the block: its row (pair_rows_lanes)
};

// The near entries of a block as the lanes read them (kernels_lanes.h run_groups): group(q0,
// lanes) looks up each lane's spheres, clumps, parameters and history; result(l, out) keeps
// lane l's result, or evaluates it by the scalar path where the lanes declined it.
template <class Eval>
struct NearLanes {
  const Model& m;
  NeighbourList& nb;
  const State& s;
  const Eval& eval;
  NearEntries& near;
  static constexpr int kMax = 8;
  size_t q0 = 0;
  const Entry* e[kMax] = {};
  size_t ci[kMax] = {}, cj[kMax] = {};
  const contact::PairParams* p[kMax] = {};
  contact::History h[kMax] = {};

  size_t size() const { return near.n; }
  double dt() const { return m.stepping.dt; }
  void group(size_t first, int lanes, int n_lanes) {
    q0 = first;
    for (int l = 0; l < n_lanes; ++l) {
      e[l] = &near.e[q0 + (l < lanes ? l : 0)];  // a short group repeats its first entry
      ci[l] = static_cast<size_t>(s.sphere_clump[e[l]->i]);
      cj[l] = static_cast<size_t>(s.sphere_clump[e[l]->j]);
      p[l] = &m.pair(s.clump_contact[ci[l]].material, s.clump_contact[cj[l]].material);
      h[l] = e[l]->slot ? nb.slots.hist[e[l]->slot - 1] : contact::History{};
    }
  }
  const Vec3& d(int l) const { return e[l]->d; }
  double dist2(int l) const { return e[l]->dist2; }
  double ri(int l) const { return s.sphere_radius[e[l]->i]; }
  double rj(int l) const { return s.sphere_radius[e[l]->j]; }
  const Vec3& vel_i(int l) const { return s.vel[ci[l]]; }
  const Vec3& omega_i(int l) const { return s.omega[ci[l]]; }
  const Vec3& off_i(int l) const { return s.sphere_offset[e[l]->i]; }
  const Vec3& vel_j(int l) const { return s.vel[cj[l]]; }
  const Vec3& omega_j(int l) const { return s.omega[cj[l]]; }
  const Vec3& off_j(int l) const { return s.sphere_offset[e[l]->j]; }
  double mass_i(int l) const { return s.clump_contact[ci[l]].mass; }
  double mass_j(int l) const { return s.clump_contact[cj[l]].mass; }
  const contact::PairParams& params(int l) const { return *p[l]; }
  const contact::History& hist(int l) const { return h[l]; }
  bool eligible(int l) const { return (h[l].bonded & 1u) && p[l]->gamma > 0 && p[l]->jkr_c > 0 && p[l]->jkr_k > 0; }
  template <class Out>
  void result(int l, const Out& out) {
    EntryResult& r = near.r[q0 + static_cast<size_t>(l)];
    if (!out.ok[l]) {  // not a lane's case: the scalar path
      near_entry(m, nb, s, *e[l], false, eval, r);
      return;
    }
    r.F = contact::lanes::lane<Vec3>(out.F, l);
    r.torque_i = contact::lanes::lane<Vec3>(out.torque_i, l);
    r.tj = contact::lanes::lane<Vec3>(out.torque_j, l);
    r.h = h[l];
    r.h.tangential = contact::lanes::lane<Vec3>(out.tangential, l);
    r.h.aux = static_cast<float>(out.sqrt_a[l]);
    r.act = true;
  }
};

// How many entries ahead the rows' distance tests prefetch their partner's position and radius
// (in the paper's full case, 64k spheres, half of the rows' time was the tests waiting on these
// loads; 8 and 16 ahead measured the same: docs/performance.md, session 27).
inline constexpr uint32_t kRowsAhead = 8;

// The rows in AVX2 lanes and in AVX-512 lanes (pair_rows_lanes.inc, one source).
namespace rows_avx2 {
namespace lanes = contact::lanes::avx2;
using V = contact::lanes::V4;
#define SPREADLAB_ROWS_TARGET SPREADLAB_TARGET_AVX2
#include "engine/core/pair_rows_lanes.inc"
#undef SPREADLAB_ROWS_TARGET
}  // namespace rows_avx2
namespace rows_avx512 {
namespace lanes = contact::lanes::avx512;
using V = contact::lanes::V8;
#define SPREADLAB_ROWS_TARGET SPREADLAB_TARGET_AVX512
#include "engine/core/pair_rows_lanes.inc"
#undef SPREADLAB_ROWS_TARGET
}  // namespace rows_avx512

// Wall contacts of sphere i, added to its force and torque; slots not hit are freed. A sphere
// that owns no block works on `scratch` (its slots clear, as a block's are before a first
// contact). Returns what the sphere's ownership should become: Keep, Take (scratch holds slots
// in use: a block is to be handed to it) or Release (its block's last slot was freed).
enum class WallOwnership { Keep, Take, Release };

template <class Eval>
WallOwnership wall_sphere(const Model& m, State& s, size_t i, uint8_t near, Vec3& F, Vec3& T, const Eval& eval,
                          WallSlotSet& scratch_set) {
  WallSlots& ws = s.walls;
  const bool owned = ws.block[i] != 0;
  if (!owned && !near) return WallOwnership::Keep;  // no wall slots, no wall near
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
  }, near);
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

// The gather of spheres i0 .. i1 - 1 (a function of its own, not inlined: in contacts_team's
// body its loop compiled ~10 instructions per sphere longer, callgrind, session 21).
template <class Eval>
__attribute__((noinline)) void gather_spheres(const Model& m, State& s, size_t i0, size_t i1, const Eval& eval,
                                              WallSlotSet& scratch, std::vector<WallSlots::NewOwner>& take,
                                              std::vector<uint32_t>& release) {
  const NeighbourList& nb = s.nb;
  // the walls each sphere may touch (NeighbourList::near_walls): the blade for all once it has
  // moved a skin since the build, every wall for all when the list does not say
  const bool marked = nb.near_walls.size() == s.n_spheres();
  const bool blade_moved = std::abs(s.blade.x_front - nb.blade_x_at_build) +
                               std::abs(s.blade.z_edge - nb.blade_z_at_build) >= nb.skin;
  const uint8_t all = marked ? (blade_moved ? kNearBlade : 0) : kNearAny;
  const uint32_t* const rev_slot = nb.rev_slot.data();
  const Vec3 *const slot_f = nb.slots.f.data(), *const slot_tj = nb.slots.tj.data();
  static thread_local std::vector<uint32_t> sphere_of;  // per transposed entry of a block: its sphere (entry_owners)
  // below this many transposed entries per sphere a block takes them in one loop (the paper's
  // full case, 1.5: a sphere's loop end is a branch no predictor foresees); above, sphere by
  // sphere with its sums in registers (the bench beds, 3.5: the one loop was 4-7 % slower
  // there; session 29)
  constexpr uint32_t kGatherFlatBelow = 2;
  auto walls_and_store = [&](size_t i, Vec3 F, Vec3 T) {  // (locals: wall_sphere takes them by reference)
    const uint8_t near = static_cast<uint8_t>(all | (marked ? nb.near_walls[i] : 0));
    switch (wall_sphere(m, s, i, near, F, T, eval, scratch)) {
      case WallOwnership::Keep: break;
      case WallOwnership::Take: take.push_back({static_cast<uint32_t>(i), scratch}); break;
      case WallOwnership::Release: release.push_back(static_cast<uint32_t>(i)); break;
    }
    s.sphere_force[i] = F;
    s.sphere_torque[i] = T;
  };
  for (size_t b0 = i0; b0 < i1; b0 += kPairRowBlock) {
    const size_t b1 = std::min(b0 + kPairRowBlock, i1);
    const uint32_t q0 = nb.rev_start[b0], q1 = nb.rev_start[b1];
    if (q1 - q0 >= kGatherFlatBelow * (b1 - b0)) {
      for (size_t i = b0; i < b1; ++i) {
        // (the sums in locals of their own: F and T go to wall_sphere by reference, which kept
        // them in memory through this loop, each term waiting on the last one's store)
        Vec3 f = s.sphere_force[i], t = s.sphere_torque[i];
        for (uint32_t q = nb.rev_start[i]; q < nb.rev_start[i + 1]; ++q) {
          if (!rev_slot[q]) continue;  // does not touch
          const uint32_t slot = rev_slot[q] - 1;
          f -= slot_f[slot];
          t += slot_tj[slot];
        }
        walls_and_store(i, f, t);
      }
      continue;
    }
    // the block's transposed entries in one loop, as the rows' (pair_rows_lanes.inc); each
    // sphere's sum in its entries' order from its rows' sum, as above
    entry_owners(nb.rev_start.data(), b0, b1, sphere_of);
    Vec3 f[kPairRowBlock], t[kPairRowBlock];
    for (size_t i = b0; i < b1; ++i) f[i - b0] = s.sphere_force[i], t[i - b0] = s.sphere_torque[i];
    for (uint32_t q = q0; q < q1; ++q) {
      const uint32_t r = rev_slot[q];  // 1 + the slot where it touches, else 0
      if (!r) continue;
      const size_t at = sphere_of[q - q0] - b0;
      f[at] -= slot_f[r - 1];
      t[at] += slot_tj[r - 1];
    }
    for (size_t i = b0; i < b1; ++i) walls_and_store(i, f[i - b0], t[i - b0]);
  }
}

// The lanes the rows take (0: none, pair_row): for the fast JKR law with no rolling springs,
// the widest of Stepping::contact_lane_width that the CPU has (8: AVX-512, 4: AVX2).
template <class Eval>
constexpr bool has_lanes = std::is_same_v<Eval, FastEval<contact::FastKind::JkrViscoMindlin>>;
inline int lane_width(const Model& m, const NeighbourList& nb) {
  if (!nb.roll.empty()) return 0;
  const int w = m.stepping.contact_lane_width;
  if (w >= 8 && cpu_has_avx512()) return 8;
  return w >= 4 && cpu_has_avx2() ? 4 : 0;
}

// Every thread of the team calls this: rows, the pair slots handed out by one thread, gather,
// then the changes of wall-slot ownership collected and applied by one thread.
//
// The rows and the gather take contiguous ranges, as every other loop of the step (thread t
// takes about the same spheres in the kicks, the rows and the gather), so a sphere's
// positions, forces and pair slots stay in the cache of the core that wrote them. With
// schedule(dynamic, 128) the rows went to whichever thread was free and about half of every
// stage's data crossed between the cores each step: spheres-5k on 2 threads took 131 ns per
// sphere-step against 84 with the static split (160 on 1 thread; docs/performance.md, session
// 12). The ranges' cuts follow the threads' measured times (World's StepSplits, loop_split.h);
// they do not change a bit (each row sums in its own order; the slots are handed out in entry
// order).
template <class Eval>
void contacts_team(const Model& m, State& s, const Eval& eval, StepSplits* splits, const CloseList* close) {
  const size_t n = s.n_spheres();
  const double width = m.domain.periodic_y ? m.domain.width : 0.0;
  NeighbourList& nb = s.nb;
  const int t = omp_get_thread_num(), team = omp_get_num_threads();
  StepSplits unprepared;  // no splits given: its ranges are the even ones, its times dropped
  StepSplits& sp = splits ? *splits : unprepared;
  const RowEntries rows(nb, close);
  {
    RowSlotChanges changes;
    const double t0 = loop_clock();
    const size_t blocks = (n + kPairRowBlock - 1) / kPairRowBlock;
    const auto [b0, b1] = sp.rows.range(t, team, blocks);
    bool lanes = false;
    if constexpr (has_lanes<Eval>) {
      const int w = lane_width(m, nb);
      if ((lanes = w > 0)) {
        NearEntries near;
        for (size_t b = b0; b < b1; ++b) {
          const size_t i0 = b * kPairRowBlock, i1 = std::min(n, (b + 1) * kPairRowBlock);
          if (w == 8) rows_avx512::pair_rows_lanes(m, s, i0, i1, width, rows, eval, changes, near);
          else rows_avx2::pair_rows_lanes(m, s, i0, i1, width, rows, eval, changes, near);
        }
      }
    }
    if (!lanes) {
      for (size_t i = b0 * kPairRowBlock; i < std::min(n, b1 * kPairRowBlock); ++i) pair_row(m, s, i, width, rows, eval, changes);
    }
    sp.rows.add_time(t, loop_clock() - t0);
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
  {
    static thread_local std::vector<uint32_t> given;  // the entries given a slot (kept: no reallocation)
    given.clear();
    nb.slots.apply_pending(&given);
    for (uint32_t k : given)
      if (nb.touching[k]) nb.rev_slot[nb.rev_of[k]] = nb.slots.of[k];
  }
  // gather: row entries (summed in pair_row, sphere is i) then transposed entries (sphere is
  // j), then walls: a fixed order whatever the thread count
  WallSlotSet scratch;
  std::vector<WallSlots::NewOwner> take;
  std::vector<uint32_t> release;
  const double t0 = loop_clock();
  size_t g0 = LoopSplit::even_cut(n, t, team), g1 = LoopSplit::even_cut(n, t + 1, team);
  if (splits) {  // the spheres of this thread's clump pairs (World::step sums onto them next)
    const size_t nc = s.n_clumps(), pairs = (nc + 1) / 2;
    const auto [p0, p1] = sp.gather_second_half.range(t, team, pairs);
    g0 = static_cast<size_t>(s.clump_first_sphere[std::min(2 * p0, nc)]);
    g1 = static_cast<size_t>(s.clump_first_sphere[std::min(2 * p1, nc)]);
  }
  gather_spheres(m, s, g0, g1, eval, scratch, take, release);
  sp.gather_second_half.add_time(t, loop_clock() - t0);
  // a sphere reads only its own block, so the pool may change only once every sphere is done
  WallSlots& ws = s.walls;
  if (!take.empty() || !release.empty()) {
#pragma omp critical(spreadlab_wall_slots)
    {
      ws.pending_new.insert(ws.pending_new.end(), take.begin(), take.end());
      ws.pending_release.insert(ws.pending_release.end(), release.begin(), release.end());
    }
  }
  if (splits) return;  // World::step: its clump loop reads this thread's spheres only, and it
                       // hands the wall slots out after its region
  // the barrier also completes sphere_force/torque for the sums onto clumps that follow. The
  // pool is not read again before the next barrier, so the other threads need not wait for the
  // hand-out
#pragma omp barrier
#pragma omp single nowait
  ws.apply_pending();  // sorts by sphere: the pool's layout does not depend on the threads
}

}  // namespace

static void compute_contacts_team(const Model& m, State& s, StepSplits* splits, const CloseList* close) {
  switch (contact::fast_kind(m.law)) {
    case contact::FastKind::JkrViscoMindlin:
      contacts_team(m, s, FastEval<contact::FastKind::JkrViscoMindlin>{}, splits, close);
      break;
    case contact::FastKind::HertzViscoMindlin:
      contacts_team(m, s, FastEval<contact::FastKind::HertzViscoMindlin>{}, splits, close);
      break;
    default:
      contacts_team(m, s, GenericEval{m.law}, splits, close);
  }
}

int contact_lanes(const Model& m, const State& s) {
  return contact::fast_kind(m.law) == contact::FastKind::JkrViscoMindlin ? lane_width(m, s.nb) : 0;
}

void compute_contacts(const Model& m, State& s, StepSplits* splits, const CloseList* close) {
  if (omp_get_level() > 0) {
    compute_contacts_team(m, s, splits, close);
  } else {
#pragma omp parallel
    compute_contacts_team(m, s, splits, close);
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
      return lone_sphere_load(mass, m.stepping.gravity, s.sphere_force[first], s.sphere_torque[first]);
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
