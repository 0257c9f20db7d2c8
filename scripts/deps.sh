#!/usr/bin/env bash
# Installs spreadlab's build and run dependencies from Debian 12's packages (as root).
# Idempotent: skips apt when every package is already installed.
set -euo pipefail
PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev libglm-dev libglfw3-dev libepoxy-dev libegl-dev libegl-mesa0 libgl1-mesa-dri
  libimgui-dev libstb-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  ffmpeg gnuplot-nox xvfb xauth
  munge slurm-wlm             # tests/cluster: a single-node Slurm cluster (sweep --scheduler slurm)
  lammps openmpi-bin          # tests/lammps: spreadlab export/import lammps, mpirun -np 2 lmp
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update
  apt-get install -y --no-install-recommends "${missing[@]}"
fi
