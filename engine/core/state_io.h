// Binary State serialisation for checkpoints and the bed cache: every array of State,
// including the neighbour list with its contact history and the wall-contact slots, so that a
// resumed run continues bit-identically. Format (little-endian, as the machine writes it):
//   "SPLSTATE" magic, uint32 version, uint64 n_clumps, uint64 n_spheres, then each array as
//   uint64 element count + raw elements, in the order of write_state(); trailing uint64 FNV
//   checksum of everything before it. Readers check magic, version, sizes and checksum.
#pragma once
#include <string>

namespace spreadlab {

struct State;

// Appends the serialised state to `out`.
void write_state(const State& s, std::string& out);
// Reads a state from data[pos..]; advances pos. Throws InputError naming `origin` when the
// data is truncated, corrupt or of another version.
void read_state(const std::string& data, size_t& pos, State& s, const std::string& origin);

// Small helpers shared by writers of binary records.
void put_bytes(std::string& out, const void* p, size_t n);
void get_bytes(const std::string& in, size_t& pos, void* p, size_t n, const std::string& origin);
uint64_t fnv64(const void* p, size_t n);

}  // namespace spreadlab
