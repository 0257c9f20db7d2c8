#!/usr/bin/env bash
# The main job: installs what it needs, builds, runs the demo spreading case
# (assets/scenes/demo.toml), analyses it and renders frames and a movie of it, headless.
# Output: runs/demo/ (run directory), runs/demo/analysis/ (plots, summary), runs/demo/render/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
bash scripts/build.sh -DSPREADLAB_TESTS=OFF  # the tests are built by scripts/test.sh
out=${1:-runs/demo}
./build/bin/spreadlab run assets/scenes/demo.toml --out "$out"
./build/bin/spreadlab analyze "$out"
./build/bin/spreadlab render "$out" --out "$out/render" --frames --movie --chains
echo
echo "done: run directory $out, analysis in $out/analysis, frames and movie in $out/render"
