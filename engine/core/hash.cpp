#include "engine/core/hash.h"

#include <cstdio>
#include <cstring>

#include "engine/core/state.h"

namespace spreadlab {

namespace {
struct Fnv {
  uint64_t h = 1469598103934665603ull;
  void bytes(const void* p, size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) {
      h ^= b[i];
      h *= 1099511628211ull;
    }
  }
};
}  // namespace

uint64_t state_hash(const State& s) {
  Fnv f;
  f.bytes(&s.time, sizeof s.time);
  f.bytes(&s.step, sizeof s.step);
  f.bytes(s.pos.data(), s.pos.size() * sizeof(Vec3));
  f.bytes(s.quat.data(), s.quat.size() * sizeof(Quat));
  f.bytes(s.vel.data(), s.vel.size() * sizeof(Vec3));
  f.bytes(s.angmom.data(), s.angmom.size() * sizeof(Vec3));
  return f.h;
}

std::string hash_hex(uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace spreadlab
