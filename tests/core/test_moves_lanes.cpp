// engine/core/moves_lanes.cpp: the two largest squared moves since the lists' builds, eight
// spheres at a time, are World::step's scalar loop's, bit for bit.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "engine/core/integrate.h"
#include "engine/core/moves_lanes.h"
#include "engine/core/state.h"

using namespace spreadlab;

namespace {

// World::step's scalar loop for sphere i
void add_move(const State& s, const CloseList& close, size_t i, double width, LargestTwo& moved,
              LargestTwo& moved_close) {
  Vec3 d = s.sphere_pos[i] - s.nb.ref_pos[i];
  d.y = min_image(d.y, width);
  moved.add(norm2(d));
  moved_close.add(close_move2(d, close.offset[i]));
}

bool same(const LargestTwo& a, const LargestTwo& b) {
  return std::memcmp(&a.first, &b.first, sizeof a.first) == 0 && std::memcmp(&a.second, &b.second, sizeof a.second) == 0;
}

}  // namespace

// Random moves in every y case min_image's common branches take (within a quarter width, near
// +W and -W, -0), repeated values (the second largest equal to the largest), a non-periodic
// domain, and a block the lanes must decline (a y difference of half the width).
TEST(MovesLanes, TheTwoLargestMovesAreTheScalarLoops) {
  if (!cpu_has_avx512()) GTEST_SKIP() << "no AVX-512 on this CPU: no eight lanes";
  const size_t n = 8 * 40;
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> pick(0, 4);
  for (const double width : {60e-6, 0.0}) {
    for (int trial = 0; trial < 20; ++trial) {
      State s;
      CloseList close;
      s.sphere_pos.resize(n);
      s.nb.ref_pos.resize(n);
      close.offset.resize(n);
      for (size_t i = 0; i < n; ++i) {
        const double scale = std::pow(10.0, -9 + 3 * u(rng));  // moves from 1e-12 to 1e-6 m
        const Vec3 ref{1e-3 * u(rng), 30e-6 + 30e-6 * u(rng), 1e-4 * u(rng)};
        Vec3 d{scale * u(rng), scale * u(rng), scale * u(rng)};
        switch (pick(rng)) {
          case 0: d.y += width; break;     // wrapped across y = W
          case 1: d.y -= width; break;     // across y = 0
          case 2: d = {0.0, -0.0, 0.0}; break;
          default: break;
        }
        s.nb.ref_pos[i] = ref;
        s.sphere_pos[i] = ref + d;
        close.offset[i] = {static_cast<float>(scale * u(rng)), static_cast<float>(scale * u(rng)),
                           static_cast<float>(scale * u(rng))};
      }
      // the largest move repeated in another lane and block (so the second largest equals it)
      size_t top = 0;
      for (size_t i = 0; i < n; ++i)
        if (norm2(s.sphere_pos[i] - s.nb.ref_pos[i]) > norm2(s.sphere_pos[top] - s.nb.ref_pos[top])) top = i;
      const size_t copy = (top + 9) % n;
      s.sphere_pos[copy] = s.sphere_pos[top], s.nb.ref_pos[copy] = s.nb.ref_pos[top], close.offset[copy] = close.offset[top];
      LargestTwo moved, moved_close, lanes_moved, lanes_close;
      for (size_t i = 0; i < n; ++i) add_move(s, close, i, width, moved, moved_close);
      MovesLanes acc;
      for (size_t i = 0; i < n; i += 8) ASSERT_TRUE(add_moves_oct(acc, s, i, width, &close)) << "block " << i;
      acc.merge_into(lanes_moved, lanes_close);
      ASSERT_TRUE(same(moved, lanes_moved)) << moved.first << " " << lanes_moved.first;
      ASSERT_TRUE(same(moved_close, lanes_close));
      ASSERT_GT(moved.second, 0.0);
      // without the close list: moved alone
      MovesLanes plain;
      LargestTwo plain_moved, plain_close;
      for (size_t i = 0; i < n; i += 8) ASSERT_TRUE(add_moves_oct(plain, s, i, width, nullptr));
      plain.merge_into(plain_moved, plain_close);
      ASSERT_TRUE(same(moved, plain_moved));
      EXPECT_EQ(plain_close.first, 0.0);
    }
  }
  // half a width across in y: min_image's general case, declined with nothing added
  State s;
  s.sphere_pos.assign(8, Vec3{});
  s.nb.ref_pos.assign(8, Vec3{});
  s.sphere_pos[5].y = 30e-6;
  MovesLanes acc;
  EXPECT_FALSE(add_moves_oct(acc, s, 0, 60e-6, nullptr));
  LargestTwo a, b;
  acc.merge_into(a, b);
  EXPECT_EQ(a.first, 0.0);
  EXPECT_TRUE(add_moves_oct(acc, s, 0, 0.0, nullptr));  // not periodic: no minimum image
  acc.merge_into(a, b);
  EXPECT_EQ(a.first, 30e-6 * 30e-6);
}
