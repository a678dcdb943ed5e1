#!/usr/bin/env bash
# Sets up and runs forestinv on the bundled demo inputs.
# Until the simulator lands, the demo describes real public files from
# ../shared/data: a ROS 1 survey bag (IMU + GNSS) and a terrestrial forest plot.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
SHARED="${FORESTINV_SHARED:-../shared/data}"
if [ ! -d "$SHARED" ]; then
  echo "demo: $SHARED not found (set FORESTINV_SHARED to the shared data folder)" >&2
  exit 1
fi
echo
echo "== forestinv info $SHARED/rosbag/robot_localization_test1.bag"
build/forestinv info "$SHARED/rosbag/robot_localization_test1.bag"
echo
echo "== forestinv info $SHARED/forest/treels_pine_plot.las"
build/forestinv info "$SHARED/forest/treels_pine_plot.las"
