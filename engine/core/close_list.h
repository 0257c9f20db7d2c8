// The close list: for each row of the neighbour list, the entries whose spheres are within their
// contact reach (r_i + r_j + interaction range) plus a close skin, and those that hold a pair
// slot. The pair rows test these entries each step instead of the whole row.
//
// Why: the neighbour list's skin makes it last hundreds to thousands of steps (a sphere moves
// ~1e-9 m per step), so most of its entries are far: spheres-5k holds 3.5 entries per sphere,
// 0.8 of them touching, and the rows' distance tests of the far ones (each a load of the
// partner's position and a branch) were ~40 % of the rows (session 24). The close list is a
// second Verlet level over the first: built from the list's rows (no cell search), kept while
// the two largest moves since its build sum to less than the close skin (list_may_miss_pairs:
// an entry left out was that much beyond its reach, so it stays far).
//
// It changes no bit: an entry left out is far at every step the close list is used and holds no
// pair slot, so testing it would do nothing; the rows meet the close entries in the list's
// order, so every sum has the same terms in the same order. It is scratch of World (not in
// State, not in state files): rebuilt after any rebuild of the neighbour list, a change of the
// sphere count, World::prepare / set_ready / invalidate.
//
// Speed only, and adapted as it runs: a close list that lasted fewer than kCloseShortLife steps
// before its spheres moved out of it doubles the next one's skin, one that lasted more than
// kCloseLongLife halves it, within [skin / 1024, skin / 2]; and one that still holds most of the
// list's entries is given up (kCloseUseRatio), for longer each time it is given up again.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/core/neighbours.h"
#include "engine/core/vec3.h"

namespace spreadlab {

struct Model;
struct State;

inline constexpr int64_t kCloseShortLife = 8, kCloseLongLife = 24;  // steps (session 24, spheres-5k)
inline constexpr double kCloseFractionMin = 1.0 / 1024, kCloseFractionMax = 0.5;
// A close list that holds more than this share of the list's entries, while its last one did
// not last long (its skin is not shrinking), is given up: after the g-th give-up in a row it is
// tried again 2^(g-1) builds of the list later (1, 2, 4 ... 32)
// (session 24: the spreading case's, ~0.4-0.5 of the list with the blade's spheres expiring it
// every ~16-19 steps, did not make the step faster; the settled bench beds' 0.19-0.27 made it
// 15-25 % faster).
inline constexpr double kCloseUseRatio = 0.35;

struct CloseList {
  struct Offset {
    float x, y, z;  // m
  };
  // written by build_close_list (in the force stage's region), read by the pair rows
  std::vector<uint32_t> start;   // size n_spheres + 1: row i's close entries are k[start[i] .. start[i+1])
  std::vector<uint32_t> k;       // entries of the neighbour list (ascending within a row)
  std::vector<Offset> offset;    // per sphere: its position at the build less NeighbourList::ref_pos
                                 // (y by its minimum image), rounded to float: World::step measures
                                 // the moves since the build from it and ref_pos
  // written by build_close_list, and World::step (valid, moved_out)
  double fraction = 1.0 / 8;     // the close skin over the list's skin, for the next build (adapted)
  double skin = 0;               // m, the close skin of the build
  int64_t list_build = -1;       // NeighbourList::builds at the build
  int64_t built_step = 0;        // State::step at the build
  int64_t builds = 0;            // number of builds so far
  int64_t last_life = INT64_MAX; // steps the last one that moved out lasted (none yet: long)
  int64_t off_until_list_build = 0;  // NeighbourList::builds from which on it is tried again
  int give_ups = 0;              // builds given up in a row (each doubles the wait, up to 32 lists)
  bool valid = false;            // built for the current list, and used
  bool moved_out = false;        // set when its spheres moved out of it (not when the list was rebuilt)
};

// Whether `c` is valid for this neighbour list and sphere count.
bool close_list_fits(const CloseList& c, const NeighbourList& nb, size_t n_spheres);
// Whether World::step builds a close list for this neighbour list: not while it waits after
// giving one up (1, 2, 4 ... 32 list builds after 1, 2, 3 ... give-ups in a row).
inline bool close_list_wanted(const CloseList& c, const NeighbourList& nb) { return nb.builds >= c.off_until_list_build; }
// Whether its spheres may have moved out of it: the two largest squared moves since its build
// (`moved`, m^2, close_move2) sum to its skin, less 1e-3 of it and twice the offsets' rounding.
bool close_list_moved_out(const CloseList& c, double list_skin, const LargestTwo& moved);
// The squared move of a sphere since the close list's build (m^2) from its move since the
// list's build (d: position - ref_pos, y by its minimum image) and its close-list offset.
inline double close_move2(const Vec3& d, const CloseList::Offset& o) { return norm2(d - Vec3{o.x, o.y, o.z}); }

// Builds `c` from the state's neighbour list and sphere positions (first adapting its skin if
// its last one moved out); valid unless given up (kCloseUseRatio). Called inside an OpenMP
// parallel region by every thread of the team, or outside one (then on one thread); the list is
// the same whatever the thread count.
void build_close_list(const Model& model, const State& state, CloseList& c);

}  // namespace spreadlab
