#!/usr/bin/env bash
# Builds and runs every test: installs what it needs, builds Release with tests, runs ctest
# (unit and physics tests, the CLI bad-input battery, headless rendering, the window under
# Xvfb, the Slurm cluster and LAMMPS round trip), then the AddressSanitizer +
# UndefinedBehaviorSanitizer build of the test suite (scripts/sanitize-tests.sh;
# SPREADLAB_SANITIZE_TESTS=0 leaves it out).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
bash scripts/build.sh -DSPREADLAB_TESTS=ON
export SPREADLAB_CACHE="${SPREADLAB_CACHE:-$PWD/build/cache}"
# short OpenMP spin before sleeping: test executables do not re-exec as spreadlab does
export GOMP_SPINCOUNT="${GOMP_SPINCOUNT:-10000}"
# as many tests at a time as cores: the tests are independent (own temp folders, Xvfb on a
# free display, atomic bed-cache writes of identical content), and CI has 20 minutes
(cd build && ctest --output-on-failure -j"$(nproc)" --timeout 900)
if [ "${SPREADLAB_SANITIZE_TESTS:-1}" = 1 ]; then
  bash scripts/sanitize-tests.sh
fi
