# Benchmarks (docs/performance.md): the standard scenes used by `spreadlab bench`, and the
# Google Benchmark microbenchmarks of the kernels (target bench_micro; not a test).
add_library(spreadlab_bench STATIC scenes.cpp)
target_include_directories(spreadlab_bench PUBLIC ${SPREADLAB_ROOT})
target_link_libraries(spreadlab_bench PUBLIC spreadlab_core spreadlab_scene)
if(TARGET spreadlab)
  target_link_libraries(spreadlab PRIVATE spreadlab_bench)
endif()

# The stand-alone bench executables; the sanitizer build leaves them out (scripts/sanitize-tests.sh).
option(SPREADLAB_BENCH_TOOLS "Build bench_micro and spreadlab-bench" ON)
if(NOT SPREADLAB_BENCH_TOOLS)
  return()
endif()

find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(bench_micro micro/bench_kernels.cpp)
  target_link_libraries(bench_micro PRIVATE spreadlab_bench benchmark::benchmark)
endif()

# The bench subcommand alone (app/main.cpp + app/cmd_bench.cpp): `spreadlab-bench bench ...`
# behaves as `spreadlab bench ...` and builds even while other subcommands are being changed.
add_executable(spreadlab-bench ${SPREADLAB_ROOT}/app/main.cpp ${SPREADLAB_ROOT}/app/commands.cpp
               ${SPREADLAB_ROOT}/app/cmd_bench.cpp)
target_include_directories(spreadlab-bench PRIVATE ${SPREADLAB_ROOT})
target_link_libraries(spreadlab-bench PRIVATE spreadlab_bench CLI11::CLI11 nlohmann_json::nlohmann_json)

# The cores' cache-line round trip (printed beside 2-thread timings: bench/time_demo.sh).
find_package(Threads REQUIRED)
add_executable(core_pingpong core_pingpong.cpp)
target_link_libraries(core_pingpong PRIVATE Threads::Threads)
