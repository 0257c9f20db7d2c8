// The contact histories and forces of the neighbour list's entries, stored only for the pairs
// that touch or hold a bond. A Verlet list holds every pair within the cutoff plus the skin
// (3.6 entries per sphere in a settled bed), but only about half of them touch (1.7 per
// sphere), and an entry that does not touch has a clear history and no force. So an entry
// holds a 4-byte slot index (0 = none) and the touching pairs own a slot of 32 + 24 bytes in a
// pool, against 56 bytes for every entry before (docs/performance.md, session 11).
//
// Slots change owners only between the force stage's loops, as the wall slots do
// (wall_slots.h): compute_contacts collects the entries that begin to touch (with the history
// and force of their first step) and the slots of those that let go, and apply_pending() takes
// the slots back and hands them out in entry order, before the gather reads the forces. The
// pool's layout is thus a function of the trajectory alone, not of the thread count; at every
// neighbour rebuild it is renumbered in entry order (compact), so that the rows read it
// nearly in sequence.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/contact/law.h"
#include "engine/core/vec3.h"

namespace spreadlab {

struct PairSlots {
  std::vector<uint32_t> of;             // per list entry: 1 + its slot, 0 = none (update_neighbours,
                                        // compute_contacts)
  std::vector<contact::History> hist;   // per slot: the pair's history, the row sphere's view
                                        // (compute_contacts)
  std::vector<Vec3> f;                  // per slot: N, this step's force on the row's sphere i,
                                        // valid where the entry touches (compute_contacts)
  std::vector<Vec3> tj;                 // per slot: N m, this step's torque on the partner j
                                        // about its centre, cross(lj, -F) - M (M: the rolling
                                        // torque on i, if any; session 23: the only place it is
                                        // kept), valid where the entry touches: scratch of the force
                                        // stage (its rows write it, its gather reads it; not in
                                        // state files)
  std::vector<uint32_t> free;           // slots not in use; the last one freed is reused first

  // filled by the force stage's threads, applied by apply_pending (empty between steps)
  struct New {
    uint32_t entry;
    contact::History h;
    Vec3 f, tj;
  };
  std::vector<New> pending_new;
  std::vector<uint32_t> pending_release;  // slot indices + 1 of entries that let go

  // The entry's history (clear when it holds no slot).
  contact::History history(size_t k) const {
    const uint32_t s = of[k];
    return s ? hist[s - 1] : contact::History{};
  }
  size_t n_slots() const { return hist.size(); }
  // Frees the released slots (sorted), then gives the new entries (sorted) a slot each, the
  // free ones first; `given` (if not null) receives those entries, in that order.
  void apply_pending(std::vector<uint32_t>* given = nullptr);
  // Renumbers the slots in entry order, none free; the pool keeps 1/8 of room to grow.
  void compact();
  // "" when consistent (every entry's slot in range and owned once, the free ones unowned).
  const char* check() const;
  // From one history, force and touching flag per entry (state files before version 7): a
  // slot for every entry that touches or holds a bond.
  static PairSlots from_dense(const std::vector<contact::History>& hist, const std::vector<Vec3>& f,
                              const std::vector<uint8_t>& touching);
};

}  // namespace spreadlab
