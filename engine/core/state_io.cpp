#include "engine/core/state_io.h"

#include <cstring>
#include <stdexcept>
#include <type_traits>

#include "engine/core/state.h"
#include "engine/util/errors.h"

namespace spreadlab {

namespace {
constexpr char kMagic[8] = {'S', 'P', 'L', 'S', 'T', 'A', 'T', 'E'};
constexpr uint32_t kVersion = 8;  // 2: no per-entry torque on i (nb.ti); 3: wall keys,
                                  // histories and rolling springs in separate arrays, the
                                  // springs only where the law has a rolling model; 4: wall
                                  // slots only for the spheres that touch a wall (WallSlots);
                                  // 5: the torque on j (nb.tj) only with a rolling model
                                  // (empty otherwise; the reverse index's places are not
                                  // stored, rebuilt on read);
                                  // 6: the clumps' force and torque only with body forces
                                  // (stores_clump_load; empty otherwise, read files of 1-5
                                  // keep theirs until World::prepare/set_ready sizes them);
                                  // 7: histories and forces only for the touching or bonded
                                  // list entries (PairSlots; older files converted on read).
                                  // Since session 23 the array of the torques on j per entry
                                  // (nb.tj of versions 1-7; from 5 only with a rolling model;
                                  // now kept only in the pair slots) is
                                  // written empty and read past: the force stage recomputes
                                  // the torques before it reads them (World::prepare);
                                  // 8: the list's skin (nb.skin; files of 1-7 read it as 0,
                                  // not known, so the list is rebuilt at its first check)

// A contact history and a wall slot as versions 1 and 2 stored them (56 and 64 bytes)
struct HistoryV2 {
  Vec3 tangential, rolling;
  uint32_t bonded = 0;
  float aux = 0;
};
struct WallSlotV2 {
  uint32_t key = 0;
  HistoryV2 hist;
};
contact::History from_v2(const HistoryV2& h) {
  contact::History out;
  out.tangential = h.tangential;
  out.bonded = h.bonded;
  out.aux = h.aux;
  return out;
}

template <class T>
void put(std::string& out, const T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  put_bytes(out, &v, sizeof v);
}
template <class T>
void put_vec(std::string& out, const std::vector<T>& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  put<uint64_t>(out, v.size());
  put_bytes(out, v.data(), v.size() * sizeof(T));
}
template <class T>
void get(const std::string& in, size_t& pos, T& v, const std::string& origin) {
  get_bytes(in, pos, &v, sizeof v, origin);
}
template <class T>
void get_vec(const std::string& in, size_t& pos, std::vector<T>& v, const std::string& origin) {
  uint64_t n = 0;
  get(in, pos, n, origin);
  if (n > (in.size() - pos) / sizeof(T)) throw InputError(origin + ": corrupt state (array size)");
  v.resize(n);
  get_bytes(in, pos, v.data(), n * sizeof(T), origin);
}

// version: the file's; version 1 also held a per-entry torque on i (nb.ti), read and dropped.
template <class Io>
void each_array(Io&& io, auto& s, uint32_t version = kVersion) {
  io(s.clump_type); io(s.clump_first_sphere); io(s.pos); io(s.quat); io(s.vel); io(s.angmom);
  io(s.omega); io(s.force); io(s.torque);
  io(s.sphere_clump); io(s.sphere_radius); io(s.sphere_pos); io(s.sphere_offset);
  io(s.sphere_force); io(s.sphere_torque);
  constexpr bool reading = !std::is_const_v<std::remove_reference_t<decltype(s)>>;
  std::vector<Vec3> no_tj;  // the torques on j per entry of versions 1-7: written empty, read past
  if (version <= 3) {  // every sphere's slots (read only)
    std::vector<uint32_t> keys;
    std::vector<contact::History> hists;
    std::vector<Vec3> rolls;
    if (version <= 2) {
      std::vector<WallSlotV2> slots;
      io(slots);
      for (const WallSlotV2& w : slots) {
        keys.push_back(w.key);
        hists.push_back(from_v2(w.hist));
        rolls.push_back(w.hist.rolling);
      }
    } else {
      io(keys); io(hists); io(rolls);
    }
    if constexpr (reading) {
      if (keys.size() != s.sphere_pos.size() * kWallSlots || hists.size() != keys.size() ||
          (!rolls.empty() && rolls.size() != keys.size()))
        throw std::length_error("wall slots");
      s.walls = WallSlots::from_dense(s.sphere_pos.size(), keys, hists, rolls);
    }
  } else {
    io(s.walls.block); io(s.walls.key); io(s.walls.hist); io(s.walls.roll); io(s.walls.free_blocks);
    if constexpr (reading) s.walls.rolling = !s.walls.roll.empty();
  }
  io(s.nb.start); io(s.nb.j);
  if (version >= 7) {
    io(s.nb.slots.of); io(s.nb.slots.hist); io(s.nb.slots.f); io(s.nb.slots.free);
    io(s.nb.roll); io(no_tj);
    if constexpr (reading) s.nb.slots.tj.assign(s.nb.slots.hist.size(), {});  // scratch, not stored
  } else {  // one history and force per entry (read only)
    std::vector<contact::History> hist;
    std::vector<Vec3> f;
    if (version <= 2) {
      std::vector<HistoryV2> hist2;
      io(hist2);
      if constexpr (reading) {
        hist.resize(hist2.size());
        s.nb.roll.resize(hist2.size());
        for (size_t k = 0; k < hist2.size(); ++k) {
          hist[k] = from_v2(hist2[k]);
          s.nb.roll[k] = hist2[k].rolling;
        }
      }
    } else {
      io(hist); io(s.nb.roll);
    }
    io(f);
    if (version == 1) {
      std::vector<Vec3> ti;
      io(ti);
    }
    io(no_tj);
    if constexpr (reading) {
      io(s.nb.touching);
      if (hist.size() != s.nb.j.size() || s.nb.touching.size() != hist.size() || f.size() != hist.size())
        throw std::length_error("pair histories");
      s.nb.slots = PairSlots::from_dense(hist, f, s.nb.touching);
    }
  }
  if (version >= 7) io(s.nb.touching);
  io(s.nb.rev_start); io(s.nb.rev_k); io(s.nb.ref_pos);
}
}  // namespace

uint64_t fnv64(const void* p, size_t n) {
  uint64_t h = 1469598103934665603ull;
  const auto* b = static_cast<const unsigned char*>(p);
  for (size_t i = 0; i < n; ++i) {
    h ^= b[i];
    h *= 1099511628211ull;
  }
  return h;
}

// (n == 0 copies nothing: an empty array's data() may be null, which memcpy must not be given)
void put_bytes(std::string& out, const void* p, size_t n) {
  if (n > 0) out.append(static_cast<const char*>(p), n);
}

void get_bytes(const std::string& in, size_t& pos, void* p, size_t n, const std::string& origin) {
  if (pos > in.size() || n > in.size() - pos) throw InputError(origin + ": truncated state data");
  if (n > 0) std::memcpy(p, in.data() + pos, n);
  pos += n;
}

void write_state(const State& s, std::string& out) {
  const size_t begin = out.size();
  put_bytes(out, kMagic, sizeof kMagic);
  put(out, kVersion);
  put<uint64_t>(out, s.n_clumps());
  put<uint64_t>(out, s.n_spheres());
  put(out, s.time);
  put(out, s.step);
  put(out, s.blade);
  put(out, s.nb.builds);
  put<uint8_t>(out, s.nb.valid ? 1 : 0);
  put(out, s.nb.skin);
  each_array([&](const auto& v) { put_vec(out, v); }, s);
  put(out, fnv64(out.data() + begin, out.size() - begin));
}

void read_state(const std::string& in, size_t& pos, State& s, const std::string& origin) {
  const size_t begin = pos;
  char magic[8];
  get_bytes(in, pos, magic, sizeof magic, origin);
  if (std::memcmp(magic, kMagic, sizeof magic) != 0) throw InputError(origin + ": not a spreadlab state");
  uint32_t version = 0;
  get(in, pos, version, origin);
  if (version < 1 || version > kVersion)
    throw InputError(origin + ": state version " + std::to_string(version) + ", expected " + std::to_string(kVersion));
  uint64_t nc = 0, ns = 0;
  get(in, pos, nc, origin);
  get(in, pos, ns, origin);
  get(in, pos, s.time, origin);
  get(in, pos, s.step, origin);
  get(in, pos, s.blade, origin);
  get(in, pos, s.nb.builds, origin);
  uint8_t valid = 0;
  get(in, pos, valid, origin);
  s.nb.valid = valid != 0;
  s.nb.skin = 0;
  if (version >= 8) get(in, pos, s.nb.skin, origin);
  try {
    each_array([&](auto& v) { get_vec(in, pos, v, origin); }, s, version);
  } catch (const std::length_error&) {
    throw InputError(origin + ": inconsistent state sizes (wall slots or pair histories)");
  }
  const uint64_t want = fnv64(in.data() + begin, pos - begin);
  uint64_t got = 0;
  get(in, pos, got, origin);
  if (got != want) throw InputError(origin + ": state checksum mismatch (corrupt file)");
  if (s.pos.size() != nc || s.sphere_pos.size() != ns || s.clump_first_sphere.size() != nc + 1 ||
      (!s.nb.roll.empty() && s.nb.roll.size() != s.nb.j.size()))
    throw InputError(origin + ": inconsistent state sizes");
  if (const char* why = s.walls.check(ns); *why) throw InputError(origin + ": " + why);
  if (s.nb.slots.of.size() != s.nb.j.size() || s.nb.touching.size() != s.nb.j.size())
    throw InputError(origin + ": inconsistent state sizes (pair slots)");
  if (const char* why = s.nb.slots.check(); *why) throw InputError(origin + ": " + why);
  for (size_t k = 0; k < s.nb.touching.size(); ++k)
    if (s.nb.touching[k] && !s.nb.slots.of[k]) throw InputError(origin + ": a touching pair without its history");
  if (s.nb.start.size() == ns + 1 && !s.nb.start.empty() && s.nb.start.back() == s.nb.j.size())
    build_reverse_index(s.nb, ns);  // rev_start and rev_k come out as read
  else if (!s.nb.j.empty())
    throw InputError(origin + ": inconsistent state sizes (neighbour list)");
}

}  // namespace spreadlab
