#!/usr/bin/env bash
# Sets up and runs forestinv on the bundled demo: a simulated 16 × 16 m birch
# plot surveyed by a MID360 on a small vehicle (configs/sim/demo-small.json),
# written to out/demo/, then described with `forestinv info`.
# The processing stages join the demo as they land.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
mkdir -p out
echo
echo "== forestinv simulate --preset demo-small --out out/demo"
build/forestinv simulate --preset demo-small --out out/demo --overwrite
echo
echo "== forestinv info out/demo/survey.bag"
build/forestinv info out/demo/survey.bag
echo
echo "Ground truth: out/demo/trees.csv (open it in a spreadsheet), trajectory.tum, dem.tif, truth_map.pcd"
SHARED="${FORESTINV_SHARED:-../shared/data}"
if [ -f "$SHARED/forest/treels_pine_plot.las" ]; then
  echo
  echo "== forestinv info $SHARED/forest/treels_pine_plot.las (a real terrestrial scan)"
  build/forestinv info "$SHARED/forest/treels_pine_plot.las"
fi
