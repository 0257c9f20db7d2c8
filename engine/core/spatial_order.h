// Memory order of clumps along a space-filling curve. The pair loop reads, for every entry of
// sphere i's row, the partner's position, radius, clump, velocity and spin: when neighbours in
// space are neighbours in memory those reads hit the cache. Beds are built layer by layer on a
// lattice (x fastest), so a sphere's neighbour above is a whole layer away in memory: at 50k
// spheres that is megabytes, beyond the L2 cache, and the cost per sphere-step doubled from 5k
// to 50k spheres (docs/performance.md). Sorting the clumps along a Morton (Z-order) curve of
// cells of about a sphere diameter keeps a sphere's neighbours within a few hundred indices.
// A bed of two kinds of clumps (plain spheres and multi-sphere clumps: the paper's powder has
// both) is sorted kind first, then along the curve: the integrator takes eight clumps of one
// kind at a time in vector lanes (integrate.h), which one curve through both kinds would leave
// mixed. A spreading case's clump types (one per clump, numbered in the settled order) are not
// renumbered, so the sorted clumps read them scattered: what that costs on 1 thread, and what
// the order gains on 2, is measured in docs/performance.md, session 31.
//
// A permutation only relabels: the physics is the same, the contact history (tangential
// springs, rolling springs, JKR bonds) and the wall-contact slots travel with their spheres, and
// a pair whose order flips (i < j becomes j' < i') has its history's vectors negated (they are
// i's view of the pair: the spring on i, the rolling torque on i). Only the summation order of
// the forces changes, so the last bits do.
#pragma once
#include <cstdint>
#include <vector>

namespace spreadlab {

struct Model;
struct State;

// The clumps of `s`, plain spheres first, each kind in Morton order of their centres of mass
// over cells of edge `cell` (m; y wrapped into the periodic width when the domain is
// periodic): order[new] = old. Ties (same kind and cell) keep their current order, so the order
// is a pure function of the state.
std::vector<uint32_t> morton_clump_order(const Model& m, const State& s, double cell);

// Relabels clumps (and their spheres, wall slots and neighbour-list entries with their history)
// so that new clump k is old clump order[k]. `order` must be a permutation of the clumps.
void permute_clumps(const Model& m, State& s, const std::vector<uint32_t>& order);

// Both, with a cell of the largest sphere diameter. Returns false (and changes nothing) when the
// clumps already are in that order.
bool sort_clumps_spatially(const Model& m, State& s);

}  // namespace spreadlab
