// Wall contacts of the spheres (base cylinders, blade, planes), stored only for the spheres that
// touch a wall. A sphere that touches one owns a block of kWallSlots slots in a pool (a key
// naming the wall and the contact history of each slot); the others own nothing. Most spheres of
// a bed never touch a wall, so per sphere this costs 4 bytes plus the pool's share, against
// kWallSlots x (4 + 32 [+ 24 rolling]) bytes when every sphere had its slots (measured in
// docs/performance.md).
//
// Blocks change owners only between the force stage's loops: compute_contacts collects the
// spheres that first touch a wall (with the slots of their first step) and those whose last
// slot was freed, and apply_pending() hands out and takes back blocks in sphere order. The pool's
// layout is thus a function of the trajectory alone, not of the thread count; the results never
// depend on it (a sphere reads only its own block).
#pragma once
#include <cstdint>
#include <vector>

#include "engine/contact/law.h"
#include "engine/core/vec3.h"

namespace spreadlab {

inline constexpr int kWallSlots = 4;

// One sphere's slots as the force stage sees them (a block of the pool, or a scratch copy).
struct WallSlotSet {
  uint32_t key[kWallSlots] = {};
  contact::History hist[kWallSlots] = {};
  Vec3 roll[kWallSlots] = {};
  void clear() {
    for (int q = 0; q < kWallSlots; ++q) {
      key[q] = 0;
      hist[q] = contact::History{};
      roll[q] = Vec3{};
    }
  }
  bool any() const {
    for (uint32_t k : key)
      if (k) return true;
    return false;
  }
};

struct WallSlots {
  std::vector<uint32_t> block;         // n_spheres: 1 + the sphere's block, 0 = none (setup,
                                       // compute_contacts via apply_pending)
  std::vector<uint32_t> key;           // n_blocks * kWallSlots: 0 = free slot, else
                                       // (wall id << 24 | sub index) + 1 (compute_contacts)
  std::vector<contact::History> hist;  // n_blocks * kWallSlots: a free slot's is clear
  std::vector<Vec3> roll;              // N m, n_blocks * kWallSlots rolling springs; empty when
                                       // the law has no rolling model (size_rolling_springs)
  std::vector<uint32_t> free_blocks;   // blocks owned by no sphere, a stack (apply_pending)
  bool rolling = false;                // the pool keeps rolling springs (size_rolling_springs)

  // scratch of one force stage (not part of the state's content)
  struct NewOwner {
    uint32_t sphere;
    WallSlotSet slots;
  };
  std::vector<NewOwner> pending_new;
  std::vector<uint32_t> pending_release;

  size_t n_blocks() const { return key.size() / kWallSlots; }
  // key of sphere i's slot q (0 when free or when the sphere owns no block)
  uint32_t key_of(size_t i, int q) const {
    return block[i] ? key[(block[i] - 1) * size_t(kWallSlots) + size_t(q)] : 0u;
  }
  size_t slots_in_use() const;
  // every sphere free of walls (keeps n_spheres; releases the pool)
  void clear();
  // hands out blocks to pending_new and takes back pending_release, in sphere order
  void apply_pending();
  // the slots sphere by sphere (n_spheres * kWallSlots each; roll empty unless rolling):
  // the layout-free content, for files of version 3 and for tests
  void to_dense(std::vector<uint32_t>& keys, std::vector<contact::History>& hists, std::vector<Vec3>& rolls) const;
  static WallSlots from_dense(size_t n_spheres, const std::vector<uint32_t>& keys,
                              const std::vector<contact::History>& hists, const std::vector<Vec3>& rolls);
  // "" when the arrays fit together for n spheres, else what is wrong
  const char* check(size_t n_spheres) const;
};

}  // namespace spreadlab
