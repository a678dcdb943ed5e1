#!/usr/bin/env bash
# Sets up and runs forestinv on a simulated survey like the paper's Forest_01:
# a 25 × 25 m birch plot surveyed for 3 minutes by a MID360 on a small vehicle
# (configs/sim/paper-birch-25m.json), written to out/demo/; the whole pipeline
# on its bag (trajectory and inventory checked against the truth); then the
# inventory stages on the simulator's point-cloud map with the geometric
# segmenter (the map's truth labels are not used); and the same on a real
# terrestrial scan when ../shared/data is present. About 5 minutes after the
# build; FORESTINV_DEMO_PRESET=demo-small (a 16 × 16 m plot, 80 s) takes one.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
mkdir -p out
echo
PRESET="${FORESTINV_DEMO_PRESET:-paper-birch-25m}"
case "$PRESET" in
  paper-birch-25m) HALF=12.5 ;;
  demo-small) HALF=8 ;;
  *) echo "demo: FORESTINV_DEMO_PRESET is paper-birch-25m or demo-small" >&2; exit 2 ;;
esac
echo "== forestinv simulate --preset $PRESET --out out/demo"
build/forestinv simulate --preset "$PRESET" --out out/demo --overwrite
echo
echo "== forestinv info out/demo/survey.bag"
build/forestinv info out/demo/survey.bag
echo
echo "== forestinv run out/demo/survey.bag --work out/demo-run (odometry → segment → inventory)"
build/forestinv run out/demo/survey.bag --work out/demo-run --force \
  --set "input.imu_from_lidar_xyz_qxyzw=[0,0,0.1,0,0,0,1]"
build/forestinv evaluate trajectory --estimate out/demo-run/odometry/trajectory.tum --truth out/demo/trajectory.tum
build/forestinv evaluate inventory --trees out/demo-run/report/trees.csv --truth out/demo/trees.csv \
  --uncounted out/demo/saplings.csv \
  --estimate-trajectory out/demo-run/odometry/trajectory.tum --truth-trajectory out/demo/trajectory.tum
echo
echo "== forestinv run out/demo/truth_map.pcd --work out/demo-inventory (map input, geometric segmentation)"
build/forestinv run out/demo/truth_map.pcd --work out/demo-inventory --force \
  --set segment.method=geometric --set "report.boundary_xy_m=[-$HALF,-$HALF,$HALF,-$HALF,$HALF,$HALF,-$HALF,$HALF]"
echo
echo "== forestinv evaluate inventory (against the simulator's trees.csv)"
build/forestinv evaluate inventory --trees out/demo-inventory/report/trees.csv --truth out/demo/trees.csv \
  --uncounted out/demo/saplings.csv
SHARED="${FORESTINV_SHARED:-../shared/data}"
if [ -f "$SHARED/forest/treels_pine_plot.las" ]; then
  echo
  echo "== forestinv run $SHARED/forest/treels_pine_plot.las --work out/pine-plot (a real terrestrial scan)"
  build/forestinv run "$SHARED/forest/treels_pine_plot.las" --work out/pine-plot --force
fi
echo
echo "Open out/demo-inventory/report/report.html in a browser and report/trees.csv in a spreadsheet."
