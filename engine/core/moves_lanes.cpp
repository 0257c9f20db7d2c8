#include "engine/core/moves_lanes.h"

#include "engine/core/flat8.h"
#include "engine/core/integrate.h"
#include "engine/core/state.h"

namespace spreadlab {

void MovesLanes::merge_into(LargestTwo& moved, LargestTwo& moved_close) const {
  for (int l = 0; l < 8; ++l) {
    moved.add(first[l]);
    moved.add(second[l]);
    moved_close.add(close_first[l]);
    moved_close.add(close_second[l]);
  }
}

namespace {

using flat8::Flat;
using flat8::V8;

// LargestTwo::add in each lane
__attribute__((target(SPREADLAB_TARGET_AVX512), always_inline)) inline void add_lanes(double* first_p, double* second_p,
                                                                                      V8 v) {
  V8 first, second;
  std::memcpy(&first, first_p, sizeof first);
  std::memcpy(&second, second_p, sizeof second);
  const auto above_first = v > first, above_second = ~above_first & (v > second);
  second = above_first ? first : (above_second ? v : second);
  first = above_first ? v : first;
  std::memcpy(first_p, &first, sizeof first);
  std::memcpy(second_p, &second, sizeof second);
}

__attribute__((target(SPREADLAB_TARGET_AVX512), flatten)) bool add_moves_oct_avx512(MovesLanes& acc, const State& s,
                                                                                    size_t i, double width,
                                                                                    const CloseList* close) {
  const Flat pos = flat8::load(&s.sphere_pos[i]), ref = flat8::load(&s.nb.ref_pos[i]);
  Flat d;
  for (int k = 0; k < 3; ++k) d.v[k] = pos.v[k] - ref.v[k];
  if (width > 0) {  // min_image of the y lanes, its two common cases
    for (int k = 0; k < 3; ++k) {
      const auto y = flat8::kFlatY[k];
      const V8 a = contact::lanes::avx512::abs_lanes(d.v[k]);
      const auto near = a <= 0.25 * width, wrapped = (a >= 0.75 * width) & (a <= 1.25 * width);
      if (flat8::bits(y & ~near & ~wrapped)) return false;
      const V8 across = d.v[k] > 0.0 ? d.v[k] - width : d.v[k] + width;
      d.v[k] = y ? (near ? d.v[k] + 0.0 : across) : d.v[k];
    }
  }
  add_lanes(acc.first, acc.second, flat8::norm2(d));
  if (close) {
    const Flat o = flat8::load_floats(&close->offset[i].x);
    Flat e;
    for (int k = 0; k < 3; ++k) e.v[k] = d.v[k] - o.v[k];
    add_lanes(acc.close_first, acc.close_second, flat8::norm2(e));
  }
  return true;
}

}  // namespace

bool add_moves_oct(MovesLanes& acc, const State& s, size_t i, double width, const CloseList* close) {
  return cpu_has_avx512() && add_moves_oct_avx512(acc, s, i, width, close);
}

}  // namespace spreadlab
