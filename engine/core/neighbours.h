// Neighbour search: a cell grid with a Verlet skin (rebuilt when the two largest moves since
// the build sum to the skin: list_may_miss_pairs), periodic in y when the domain is. A half list in CSR form: row i holds the
// spheres j > i of OTHER clumps within R_i + R_j + range + skin, sorted by j. The contact
// history lives beside each entry and is carried over on rebuild by merging sorted rows.
// A transposed index (rev) lets the force stage gather per-pair forces onto spheres in a fixed
// order, so results do not depend on the thread count.
#pragma once
#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/contact/law.h"
#include "engine/core/pair_slots.h"
#include "engine/core/vec3.h"

namespace spreadlab {

struct Model;
struct State;

struct NeighbourList {
  std::vector<uint32_t> start;       // size n_spheres + 1: row i is [start[i], start[i+1])
  std::vector<uint32_t> j;           // partner sphere of each entry
  // contact history of each entry that touches or holds a bond, and the force on i (N) of each
  // that touches: a slot each in a pool (pair_slots.h); an entry without one has a clear history
  PairSlots slots;
  std::vector<Vec3> roll;            // N m, rolling spring of each entry (the elastic rolling
                                     // torque on i); empty when the law has no rolling model
  std::vector<uint8_t> touching;     // 1 when the pair exerted a force this step (it then holds
                                     // a slot; so does a pair that holds a bond)
  // transposed index: entries k with j[k] == s are rev_k[rev_start[s] .. rev_start[s+1]), and
  // rev_of[k] is entry k's place there (rev_k[rev_of[k]] == k); written by build_reverse_index
  std::vector<uint32_t> rev_start, rev_k, rev_of;
  // per place q of the transposed index: 1 + the pair slot of entry rev_k[q] where it touches
  // this step, 0 where it does not (the force stage: the rows write the entries that begin or
  // stop touching, the hand-out the new contacts' slots; the gather reads it in sequence
  // instead of looking up each entry's touching flag and then its slot). Between steps it is
  // touching ? 1 + slot : 0 for every entry, so the rows need not write the others; whatever
  // renumbers or restores the slots or flags refills it (refill_rev_slot: build_reverse_index,
  // prepare)
  std::vector<uint32_t> rev_slot;
  std::vector<Vec3> ref_pos;         // m, sphere positions at the last build
  // m, the skin of the last build (update_neighbours: the model's, or World's tuned one,
  // skin_tuner.h); 0 = not known (a list read from a file, which does not hold it: the next
  // check rebuilds it, which changes no bit)
  double skin = 0;
  // per sphere, the walls it may touch before the next build (walls.h walls_near bits): at the
  // build, the base and planes within its reach + the skin (no sphere moves the skin before the
  // next build), the blade within its reach + twice the skin (the gather looks at the blade for
  // every sphere once the blade has moved a skin since the build). Another size
  // than the spheres' (a list read, re-sorted or grown since its build): every wall near.
  // Written by update_neighbours, read by the force stage's gather
  std::vector<uint8_t> near_walls;
  double blade_x_at_build = 0, blade_z_at_build = 0;  // m, the blade's x_front and z_edge then
  int64_t builds = 0;                // number of builds so far
  bool valid = false;

  // This step's force on the row's sphere of entry k (N); only where touching[k].
  const Vec3& force(size_t k) const { return slots.f[slots.of[k] - 1]; }
  contact::History history(size_t k) const { return slots.history(k); }
  size_t size() const { return j.size(); }
};

// The two largest of a set of values (>= 0), as an OpenMP reduction (largest_two): each thread
// keeps its own, then they are merged (the same two whatever the order).
struct LargestTwo {
  double first = 0, second = 0;
  void add(double v) {
    if (v > first) {
      second = first;
      first = v;
    } else if (v > second) {
      second = v;
    }
  }
  void merge(const LargestTwo& o) {
    add(o.first);
    add(o.second);
  }
};
#pragma omp declare reduction(largest_two : LargestTwo : omp_out.merge(omp_in)) initializer(omp_priv = LargestTwo{})

// Whether the list may miss a pair, given the two largest squared moves (m^2) of spheres since
// its build: a pair it does not hold was at least the skin beyond its reach at the build, and
// has come closer since by at most the sum of its two spheres' moves, so the list holds every
// contact while the two largest moves sum to less than the skin. (The usual rule, every move
// below half the skin, implies this one; one sphere flying off the heap no longer rebuilds the
// list for all.) The list's extra pairs never act, so when it is rebuilt changes no bit
// (tests/core/test_neighbours.cpp, test_world.cpp).
inline bool list_may_miss_pairs(const LargestTwo& moved, double skin) {
  return std::sqrt(moved.first) + std::sqrt(moved.second) >= skin;
}

// Rebuilds the list if needed (first call, or list_may_miss_pairs with the list's own skin),
// with `skin` (m; 0 = the model's, Stepping::skin). Returns true when it rebuilt.
bool update_neighbours(const Model& model, State& state, bool force_rebuild = false, double skin = 0);

// Rebuilds the transposed index (rev_start, rev_k, rev_of; rev_slot by refill_rev_slot) of a
// list with n spheres from its start and j.
void build_reverse_index(NeighbourList& nb, size_t n);
// rev_slot from the entries' touching flags and slots (all clear where their sizes are not the
// list's yet): what the force stage keeps between steps, it writes only the entries that change.
void refill_rev_slot(NeighbourList& nb);

// Minimum-image y difference for a periodic domain of width w (w <= 0: not periodic):
// dy - w * nearbyint(dy / w). The pair loops call it for every list entry, where |dy| is almost
// always well inside [-w/4, w/4] (nearbyint gives +-0) or near +-w (it gives +-1); there the
// result is written without the division and the libm call, with the same bits: dy - w * (+-0)
// is dy + 0.0 (which turns -0 into +0 as the subtraction does) and dy - w * 1 is dy - w. Only
// the margins, where dy / w rounds near a half-integer, take the general form.
inline double min_image(double dy, double w) {
  if (w <= 0) return dy;
  const double a = std::abs(dy);
  if (a <= 0.25 * w) return dy + 0.0;
  if (a >= 0.75 * w && a <= 1.25 * w) return dy > 0 ? dy - w : dy + w;
  return dy - w * std::nearbyint(dy / w);
}

}  // namespace spreadlab
