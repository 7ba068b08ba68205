#!/usr/bin/env bash
# The main job: installs what is missing, builds (release preset) and runs the simulated robot
# learning online, printing the results tables and writing the plots under docs/results/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/install-deps.sh
cmake --preset release
cmake --build --preset release --target ogpoe-toy
out=build/release/results
mkdir -p "$out" docs/results
echo "=== 1-D online learning toy (OGPoE paper Section IV-A, Fig. 2)"
build/release/sim/toy/ogpoe-toy --seeds 20 --plot-data "$out" | tee "$out/toy.txt"
/usr/bin/python3 sim/toy/plot_toy.py "$out" docs/results/toy.png
