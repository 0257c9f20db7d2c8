// Byte helpers for the recorders' checkpoint data (raw little-endian PODs and vectors).
#pragma once
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "engine/core/state_io.h"
#include "engine/util/errors.h"

namespace spreadlab::record {

template <class T>
void put_pod(std::string& out, const T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  put_bytes(out, &v, sizeof v);
}
template <class T>
void get_pod(const std::string& in, size_t& pos, T& v, const std::string& origin) {
  get_bytes(in, pos, &v, sizeof v, origin);
}
template <class T>
void put_vector(std::string& out, const std::vector<T>& v) {
  put_pod<uint64_t>(out, v.size());
  put_bytes(out, v.data(), v.size() * sizeof(T));
}
template <class T>
void get_vector(const std::string& in, size_t& pos, std::vector<T>& v, const std::string& origin) {
  uint64_t n = 0;
  get_pod(in, pos, n, origin);
  if (n > (in.size() - pos) / sizeof(T)) throw InputError(origin + ": corrupt checkpoint (array size)");
  v.resize(n);
  get_bytes(in, pos, v.data(), n * sizeof(T), origin);
}

}  // namespace spreadlab::record
