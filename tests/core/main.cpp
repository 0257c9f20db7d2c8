// Test main: the physics tests run single-threaded by default (a handful of spheres per test,
// where OpenMP barriers on a loaded 2-core CI machine cost more than the work; ~100x slower
// with 2 threads). SPREADLAB_TEST_THREADS=n overrides; the determinism tests set the thread
// count themselves.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cstdlib>

int main(int argc, char** argv) {
  const char* env = std::getenv("SPREADLAB_TEST_THREADS");
  omp_set_num_threads(env ? std::max(1, std::atoi(env)) : 1);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
