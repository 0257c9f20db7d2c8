#include "engine/core/pair_slots.h"

#include <algorithm>

namespace spreadlab {

namespace {
// room for 1/8 more slots (and a few), so that a pool grows by steps, not by doubling
size_t with_room(size_t n) { return n + n / 8 + 64; }
}  // namespace

void PairSlots::apply_pending(std::vector<uint32_t>* given) {
  if (pending_new.empty() && pending_release.empty()) return;
  std::sort(pending_release.begin(), pending_release.end());
  std::sort(pending_new.begin(), pending_new.end(), [](const New& a, const New& b) { return a.entry < b.entry; });
  for (uint32_t s : pending_release) free.push_back(s - 1);
  for (const New& n : pending_new) {
    uint32_t s;
    if (!free.empty()) {
      s = free.back();
      free.pop_back();
      hist[s] = n.h;
      f[s] = n.f;
      tj[s] = n.tj;
    } else {
      s = static_cast<uint32_t>(hist.size());
      if (hist.size() == hist.capacity()) {
        hist.reserve(with_room(hist.size()));
        f.reserve(with_room(f.size()));
        tj.reserve(with_room(tj.size()));
      }
      hist.push_back(n.h);
      f.push_back(n.f);
      tj.push_back(n.tj);
    }
    of[n.entry] = s + 1;
    if (given) given->push_back(n.entry);
  }
  pending_new.clear();
  pending_release.clear();
}

void PairSlots::compact() {
  size_t used = 0;
  for (uint32_t s : of) used += s != 0;
  std::vector<contact::History> h2;
  std::vector<Vec3> f2, tj2;
  h2.reserve(with_room(used));
  f2.reserve(with_room(used));
  tj2.reserve(with_room(used));
  for (uint32_t& s : of)
    if (s) {
      h2.push_back(hist[s - 1]);
      f2.push_back(f[s - 1]);
      tj2.push_back(tj[s - 1]);
      s = static_cast<uint32_t>(h2.size());
    }
  hist = std::move(h2);
  f = std::move(f2);
  tj = std::move(tj2);
  std::vector<uint32_t>().swap(free);
}

const char* PairSlots::check() const {
  if (f.size() != hist.size() || tj.size() != hist.size())
    return "pair slots: histories, forces and torques of unequal count";
  const size_t n = hist.size();
  std::vector<char> owned(n, 0);
  for (uint32_t s : of)
    if (s && (s > n || owned[s - 1]++)) return "pair slots: a slot index out of range or owned twice";
  for (uint32_t s : free)
    if (s >= n || owned[s]++) return "pair slots: a free slot out of range or owned";
  for (char o : owned)
    if (!o) return "pair slots: a slot neither owned nor free";
  return "";
}

PairSlots PairSlots::from_dense(const std::vector<contact::History>& hist, const std::vector<Vec3>& f,
                                const std::vector<uint8_t>& touching) {
  PairSlots p;
  p.of.assign(hist.size(), 0u);
  auto holds = [&](size_t k) { return (k < touching.size() && touching[k]) || hist[k].bonded; };
  size_t used = 0;
  for (size_t k = 0; k < hist.size(); ++k) used += holds(k);
  p.hist.reserve(with_room(used));  // as compact() leaves it (not push_back's doubling)
  p.f.reserve(with_room(used));
  p.tj.reserve(with_room(used));
  for (size_t k = 0; k < hist.size(); ++k) {
    if (!holds(k)) continue;
    p.hist.push_back(hist[k]);
    p.f.push_back(k < f.size() ? f[k] : Vec3{});
    p.tj.push_back({});
    p.of[k] = static_cast<uint32_t>(p.hist.size());
  }
  return p;
}

}  // namespace spreadlab
