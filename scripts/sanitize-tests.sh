#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer build of the test suite (build-asan/) and a ctest
# run of it; any sanitizer report fails the test that triggered it. Called by .ci/run.
#   scripts/sanitize-tests.sh [extra ctest args...]
# Environment:
#   JOBS                    build and test parallelism (default: nproc)
#   SANITIZE_BUILD_DIR      build folder (default: build-asan)
#   SANITIZE_EXCLUDE_LABEL  ctest -LE regex of labels left out (default:
#                           "slow|cluster|lammps|cli|bench": whole spreading runs, the Slurm
#                           cluster, the LAMMPS round trip, the command-line battery and the
#                           bench; they need the app, which this build leaves out, and run in the
#                           Release build)
#   SANITIZE_EXCLUDE_REGEX  ctest -E regex of tests left out (default: the 1e5-step energy test
#                           of a 1000-sphere gas and the two shape-generation tests: minutes
#                           under ASan, the same code as short tests; test_record, not built)
# The fuzz corpora are replayed too (SPREADLAB_FUZZ=ON with gcc builds corpus replayers).
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=${JOBS:-$(nproc)}
DIR=${SANITIZE_BUILD_DIR:-build-asan}
EXCLUDE=${SANITIZE_EXCLUDE_LABEL:-slow|cluster|lammps|cli|bench}
EXCLUDE_REGEX=${SANITIZE_EXCLUDE_REGEX:-ElasticFrictionlessGasOf1000Spheres|PowderShapes\.StoredFileEqualsRegeneration|PowderShapes\.AnotherSeedMeetsTheTargets|_NOT_BUILT}
t0=$SECONDS
# -Og: a third of the compile time of -O2 -g under ASan+UBSan (cmd_gap.cpp: 18 s vs 53 s of
# CPU; -g1 would add 20 %: reports name functions, not lines), asserts on (no NDEBUG); no
# renderer, no bench executables.
cmake -S . -B "$DIR" -DCMAKE_BUILD_TYPE=Sanitize -DCMAKE_CXX_FLAGS_SANITIZE="-Og" \
  -DSPREADLAB_SANITIZE=ON -DSPREADLAB_RENDER=OFF -DSPREADLAB_BENCH_TOOLS=OFF \
  -DSPREADLAB_FUZZ=ON >"$DIR.configure.log" 2>&1 || { cat "$DIR.configure.log"; exit 1; }
# only the test executables the sanitized run uses (not the app: its commands are exercised by
# the Release run's cli battery, and its 15 CLI11/json translation units are the costliest here)
cmake --build "$DIR" -j"$JOBS" --target test_contact test_core test_scene test_analysis test_gap \
  fuzz_scene fuzz_layer_csv fuzz_flow_csv fuzz_observations
t1=$SECONDS
# abort_on_error: a report is a test failure with a stack; detect_leaks: leaks fail too.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-2}
status=0
ctest --test-dir "$DIR" -j"$JOBS" --output-on-failure --timeout 900 -LE "$EXCLUDE" -E "$EXCLUDE_REGEX" "$@" || status=$?
echo "sanitize-tests: build $((t1 - t0)) s, tests $((SECONDS - t1)) s, exit $status"
exit $status
