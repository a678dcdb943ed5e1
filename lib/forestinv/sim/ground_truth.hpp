#pragma once
// What the simulator knows about every tree it made (written as trees.csv).
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace forestinv::sim {

struct TreeTruth {
  int32_t tree_id = 0;
  double x_m = 0, y_m = 0;   // stem axis at the ground
  double z_base_m = 0;       // ground height at the stem
  // Diameter-tape DBH: the girth of the stem's convex cross-section at 1.3 m
  // measured along the (leaning) stem axis, divided by π (cm).
  double dbh_cm = 0;
  double height_m = 0;       // top of the tree above z_base_m
  double lean_deg = 0;
  bool forked = false;
  bool sapling = false;      // thin understory stem (< 7 cm), not an inventory tree
  // Centre of the stem section at breast height (world, m).
  Eigen::Vector3d breast_height_centre_m = Eigen::Vector3d::Zero();
  // Share of the breast-height circumference that returned points during the
  // survey (0..1), filled by the survey simulation.
  double visible_fraction = 0;
};

}  // namespace forestinv::sim
