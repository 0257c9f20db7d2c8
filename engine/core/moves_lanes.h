// World::step's test of the neighbour lists' validity (the two largest squared moves of the
// spheres since the list's build, and since the close list's) eight spheres at a time in AVX-512
// lanes: each lane keeps its own two largest, merged at the end; the two largest of all are the
// same values (a multiset's two largest do not depend on the order it is read in), so the same
// rebuilds as the scalar loop (tests/core/test_moves_lanes.cpp). On a sphere bed the scalar loop
// and the blow-up test after the second half-kick were 8.5 % of a step (spheres-5k, 1 thread,
// session 27); the eight lanes take it to ~4 %.
#pragma once
#include <cstddef>

#include "engine/core/close_list.h"
#include "engine/core/neighbours.h"

namespace spreadlab {

struct State;

struct MovesLanes {
  alignas(64) double first[8] = {}, second[8] = {};              // m^2, lane l's two largest since the list's build
  alignas(64) double close_first[8] = {}, close_second[8] = {};  // m^2, the same since the close list's build
  void merge_into(LargestTwo& moved, LargestTwo& moved_close) const;
};

// Adds the squared moves of spheres i .. i + 7 to acc, as World::step's scalar loop adds them
// to its LargestTwos: position - NeighbourList::ref_pos with y by min_image (width: the periodic
// width, 0 = none), and with `close` that move less the close list's offset (close_move2).
// Returns false and adds nothing where a y difference needs min_image's general case (over a
// quarter of the width and not near one width) or the CPU lacks AVX-512: the caller adds those
// eight one at a time.
bool add_moves_oct(MovesLanes& acc, const State& s, size_t i, double width, const CloseList* close);

}  // namespace spreadlab
