// State hash for determinism checks: FNV-1a (64 bit) over the bits of time, step and every
// clump's position, orientation, velocity and angular momentum, in clump order.
#pragma once
#include <cstdint>
#include <string>

namespace spreadlab {

struct State;

uint64_t state_hash(const State& state);
std::string hash_hex(uint64_t h);  // 16 lowercase hex digits

}  // namespace spreadlab
