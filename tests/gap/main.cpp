// Test main: single-threaded physics (a sphere or two per test; OpenMP barriers cost more than
// the work on a loaded 2-core machine). SPREADLAB_TEST_THREADS=n overrides.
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
