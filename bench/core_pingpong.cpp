// core_pingpong: the round-trip time of one cache line bounced between two threads pinned to
// cores 0 and 1 (ns). The second thread's gain in the step depends on it (data one core writes
// and the other reads every step: docs/performance.md, session 21), and on this shared machine
// it changes over the day, so the 2-thread comparisons print it beside their turns
// (bench/time_demo.sh). Usage: core_pingpong [round trips, default 200000]
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

namespace {

alignas(64) std::atomic<long> ball{0};

bool pin(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  const long n = argc > 1 ? std::atol(argv[1]) : 200000;
  if (n <= 0) {
    std::fprintf(stderr, "core_pingpong: the round-trip count must be a positive integer, got '%s'\n", argv[1]);
    return 2;
  }
  if (std::thread::hardware_concurrency() < 2) {
    std::fprintf(stderr, "core_pingpong: needs two cores\n");
    return 2;
  }
  // the other thread answers every odd value with the next even one
  std::thread other([n] {
    pin(1);
    for (long k = 0; k < n; ++k) {
      while (ball.load(std::memory_order_acquire) != 2 * k + 1) {
      }
      ball.store(2 * k + 2, std::memory_order_release);
    }
  });
  pin(0);
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < n; ++k) {
    ball.store(2 * k + 1, std::memory_order_release);
    while (ball.load(std::memory_order_acquire) != 2 * k + 2) {
    }
  }
  const auto t1 = std::chrono::steady_clock::now();
  other.join();
  std::printf("core ping-pong round trip %.1f ns\n", std::chrono::duration<double>(t1 - t0).count() * 1e9 / n);
  return 0;
}
