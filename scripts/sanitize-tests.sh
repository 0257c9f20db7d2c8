#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer build of the test suite (build-asan/) and a ctest
# run of it; any sanitizer report fails the test that triggered it. Called by .ci/run.
#   scripts/sanitize-tests.sh [extra ctest args...]
# Environment:
#   JOBS                    build and test parallelism (default: nproc)
#   SANITIZE_BUILD_DIR      build folder (default: build-asan)
#   SANITIZE_EXCLUDE_LABEL  ctest -LE regex of labels left out (default: "slow|cluster|lammps":
#                           whole spreading runs, the Slurm cluster and the LAMMPS round trip;
#                           they run in the normal build)
#   SANITIZE_EXCLUDE_REGEX  ctest -E regex of tests left out (default: the 1e5-step energy test
#                           of a 1000-sphere gas: 3 min under ASan, the same code as the short ones)
#   CLI_SKIP_RUNS           1 (default): the cli battery skips its simulation runs (5 min under
#                           ASan; they run in the normal build), 0: runs them
# The fuzz corpora are replayed too (SPREADLAB_FUZZ=ON with gcc builds corpus replayers).
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=${JOBS:-$(nproc)}
DIR=${SANITIZE_BUILD_DIR:-build-asan}
EXCLUDE=${SANITIZE_EXCLUDE_LABEL:-slow|cluster|lammps}
EXCLUDE_REGEX=${SANITIZE_EXCLUDE_REGEX:-ElasticFrictionlessGasOf1000Spheres}
t0=$SECONDS
# -Og: a third of the compile time of -O2 -g under ASan+UBSan (cmd_gap.cpp: 18 s vs 53 s of
# CPU; -g1 would add 20 %: reports name functions, not lines), asserts on (no NDEBUG); no
# renderer, no bench executables.
cmake -S . -B "$DIR" -DCMAKE_BUILD_TYPE=Sanitize -DCMAKE_CXX_FLAGS_SANITIZE="-Og" \
  -DSPREADLAB_SANITIZE=ON -DSPREADLAB_RENDER=OFF -DSPREADLAB_BENCH_TOOLS=OFF \
  -DSPREADLAB_FUZZ=ON >"$DIR.configure.log" 2>&1 || { cat "$DIR.configure.log"; exit 1; }
cmake --build "$DIR" -j"$JOBS"
t1=$SECONDS
# abort_on_error: a report is a test failure with a stack; detect_leaks: leaks fail too.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export CLI_SKIP_RUNS=${CLI_SKIP_RUNS:-1}
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-2}
status=0
ctest --test-dir "$DIR" -j"$JOBS" --output-on-failure --timeout 900 -LE "$EXCLUDE" -E "$EXCLUDE_REGEX" "$@" || status=$?
echo "sanitize-tests: build $((t1 - t0)) s, tests $((SECONDS - t1)) s, exit $status"
exit $status
