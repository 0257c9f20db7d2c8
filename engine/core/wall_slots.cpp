#include "engine/core/wall_slots.h"

#include <algorithm>

namespace spreadlab {

size_t WallSlots::slots_in_use() const {
  size_t n = 0;
  for (size_t i = 0; i < block.size(); ++i)
    for (int q = 0; q < kWallSlots; ++q) n += key_of(i, q) != 0;
  return n;
}

void WallSlots::clear() {
  std::fill(block.begin(), block.end(), 0u);
  std::vector<uint32_t>().swap(key);
  std::vector<contact::History>().swap(hist);
  std::vector<Vec3>().swap(roll);
  free_blocks.clear();
  pending_new.clear();
  pending_release.clear();
}

void WallSlots::apply_pending() {
  if (pending_new.empty() && pending_release.empty()) return;
  std::sort(pending_release.begin(), pending_release.end());
  std::sort(pending_new.begin(), pending_new.end(),
            [](const NewOwner& a, const NewOwner& b) { return a.sphere < b.sphere; });
  for (uint32_t i : pending_release) {
    // its slots are already clear (the force stage frees a slot when its wall lets go)
    free_blocks.push_back(block[i] - 1);
    block[i] = 0;
  }
  for (const NewOwner& o : pending_new) {
    uint32_t b;
    if (!free_blocks.empty()) {
      b = free_blocks.back();
      free_blocks.pop_back();
    } else {
      b = static_cast<uint32_t>(n_blocks());
      key.resize(key.size() + kWallSlots, 0u);
      hist.resize(hist.size() + kWallSlots);
      if (rolling) roll.resize(roll.size() + kWallSlots);
    }
    block[o.sphere] = b + 1;
    const size_t at = size_t(b) * kWallSlots;
    for (int q = 0; q < kWallSlots; ++q) {
      key[at + q] = o.slots.key[q];
      hist[at + q] = o.slots.key[q] ? o.slots.hist[q] : contact::History{};
      if (rolling) roll[at + q] = o.slots.key[q] ? o.slots.roll[q] : Vec3{};
    }
  }
  pending_new.clear();
  pending_release.clear();
}

void WallSlots::to_dense(std::vector<uint32_t>& keys, std::vector<contact::History>& hists,
                         std::vector<Vec3>& rolls) const {
  const size_t n = block.size() * kWallSlots;
  keys.assign(n, 0u);
  hists.assign(n, contact::History{});
  rolls.assign(rolling ? n : 0, Vec3{});
  for (size_t i = 0; i < block.size(); ++i) {
    if (!block[i]) continue;
    const size_t at = size_t(block[i] - 1) * kWallSlots;
    for (int q = 0; q < kWallSlots; ++q) {
      keys[i * kWallSlots + q] = key[at + q];
      hists[i * kWallSlots + q] = hist[at + q];
      if (rolling && !roll.empty()) rolls[i * kWallSlots + q] = roll[at + q];
    }
  }
}

WallSlots WallSlots::from_dense(size_t n_spheres, const std::vector<uint32_t>& keys,
                                const std::vector<contact::History>& hists, const std::vector<Vec3>& rolls) {
  WallSlots w;
  w.block.assign(n_spheres, 0u);
  w.rolling = !rolls.empty();
  for (size_t i = 0; i < n_spheres; ++i) {
    NewOwner o{static_cast<uint32_t>(i), {}};
    for (int q = 0; q < kWallSlots; ++q) {
      const size_t k = i * kWallSlots + q;
      if (k >= keys.size()) break;
      o.slots.key[q] = keys[k];
      if (k < hists.size()) o.slots.hist[q] = hists[k];
      if (k < rolls.size()) o.slots.roll[q] = rolls[k];
    }
    if (o.slots.any()) w.pending_new.push_back(o);
  }
  w.apply_pending();
  return w;
}

const char* WallSlots::check(size_t n_spheres) const {
  if (block.size() != n_spheres) return "wall slots: one block index per sphere expected";
  if (key.size() % kWallSlots != 0 || hist.size() != key.size()) return "wall slots: pool arrays of unequal size";
  if (!roll.empty() && roll.size() != key.size()) return "wall slots: rolling springs of the wrong size";
  const size_t nb = n_blocks();
  std::vector<char> owned(nb, 0);
  for (uint32_t b : block)
    if (b) {
      if (b > nb || owned[b - 1]++) return "wall slots: a block index out of range or owned twice";
    }
  for (uint32_t b : free_blocks)
    if (b >= nb || owned[b]++) return "wall slots: a free block out of range or owned";
  return "";
}

}  // namespace spreadlab
