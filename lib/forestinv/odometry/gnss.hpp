#pragma once
// GNSS (sensor_msgs/NavSatFix) in the back-end: each fix becomes an
// observation of the antenna on a keyframe, and the map frame is tied to the
// east-north-up (ENU) frame at the first usable fix by a rigid transform
// enu_from_map — yaw and translation when the map frame is levelled (the IMU
// fixes roll and pitch), a full rotation LiDAR-only. The fixes georeference
// the map; with odometry.gnss_in_graph they also pull the keyframes, in the
// pose graph.
//
// Why georeferencing alone is the default: under a canopy a fix's error is a
// metre-scale bias that wanders over tens of seconds (multipath), while the
// LiDAR odometry drifts by centimetres over a plot; treating hundreds of such
// fixes as independent would bend the trajectory towards the bias. The
// alignment has four (six) parameters only, so the same fixes cannot distort
// the map, and their errors average down to the bias's.
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "forestinv/config/odometry_options.hpp"
#include "forestinv/core/geodesy.hpp"
#include "forestinv/core/log_messages.hpp"
#include "forestinv/io/tum.hpp"

namespace forestinv::odometry {

struct GnssObservation {
  int64_t stamp_ns = 0;
  size_t keyframe = 0;  // the keyframe nearest in time
  // The antenna at the fix's time in the keyframe's body frame, by the
  // odometry between the two (a few tenths of a second: millimetres of drift).
  Eigen::Vector3d antenna_in_keyframe = Eigen::Vector3d::Zero();
  Eigen::Vector3d enu_m = Eigen::Vector3d::Zero();    // the fix in the ENU frame
  Eigen::Vector3d sigma_m = Eigen::Vector3d::Ones();  // per-axis 1-sigma used (floored)
};

struct GnssObservations {
  bool has_origin = false;
  Geodetic origin;  // the first usable fix: the ENU frame's origin
  std::vector<GnssObservation> observations;
  size_t fixes = 0;              // every fix in the log
  size_t dropped_no_fix = 0;     // status < 0, or a non-finite position
  size_t dropped_sigma = 0;      // reported 1-sigma above gnss_max_sigma_m
  size_t dropped_outside = 0;    // before the first or after the last pose
};

// The fixes attached to keyframes. `trajectory` (the front-end's scan poses,
// sorted) places each fix's antenna; `keyframe_stamps`/`keyframe_poses` are
// the keyframes on that same trajectory. A fix's 1-sigma per axis is the root
// of its covariance diagonal (gnss_default_sigma_m when it reports none),
// floored at gnss_min_sigma_m.
GnssObservations MakeGnssObservations(const std::vector<GnssFix>& fixes,
                                      const std::vector<io::StampedPose>& trajectory,
                                      const std::vector<int64_t>& keyframe_stamps,
                                      const std::vector<Eigen::Isometry3d>& keyframe_poses,
                                      const config::OdometryOptions& options);

struct GnssAlignment {
  bool valid = false;
  std::string why_not;  // when not valid: for the user
  Eigen::Isometry3d enu_from_map = Eigen::Isometry3d::Identity();
  size_t used = 0;      // observations in the fit
  size_t outliers = 0;  // beyond gnss_loss_sigmas of the fit (down-weighted by the Cauchy loss)
  double rms_horizontal_m = 0, rms_vertical_m = 0;  // residuals of the inliers
  double extent_m = 0;  // horizontal extent of the observed antenna positions
};

// The robust (Cauchy) least-squares enu_from_map for keyframe poses `poses`:
// a closed-form start (2-D Procrustes levelled, Kabsch otherwise), then Ceres.
// Invalid, with the reason, when fewer than 3 observations remain or their
// horizontal extent is below gnss_min_extent_m (the rotation is unobservable).
GnssAlignment AlignToGnss(const std::vector<GnssObservation>& observations,
                          const std::vector<Eigen::Isometry3d>& poses, bool levelled,
                          const config::OdometryOptions& options);

// Whitened residual of one observation: (R·(T_k·a) + t − enu) / σ, with
// R = Rz(yaw) (levelled) or the quaternion q. Shared by the alignment and the
// pose graph.
struct GnssYawError {
  GnssYawError(const GnssObservation& o) : a(o.antenna_in_keyframe), enu(o.enu_m), inv_sigma(o.sigma_m.cwiseInverse()) {}
  template <class T>
  bool operator()(const T* yaw, const T* t_em, const T* t_k, const T* q_k, T* residual) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> tk(t_k), tem(t_em);
    const Eigen::Map<const Eigen::Quaternion<T>> qk(q_k);
    const Eigen::Matrix<T, 3, 1> p = qk * a.cast<T>() + tk;
    const T c = cos(yaw[0]), s = sin(yaw[0]);
    Eigen::Matrix<T, 3, 1> r(c * p.x() - s * p.y(), s * p.x() + c * p.y(), p.z());
    r += tem - enu.cast<T>();
    for (int i = 0; i < 3; ++i) residual[i] = r[i] * T(inv_sigma[i]);
    return true;
  }
  Eigen::Vector3d a, enu, inv_sigma;
};

struct GnssRotationError {
  GnssRotationError(const GnssObservation& o)
      : a(o.antenna_in_keyframe), enu(o.enu_m), inv_sigma(o.sigma_m.cwiseInverse()) {}
  template <class T>
  bool operator()(const T* q_em, const T* t_em, const T* t_k, const T* q_k, T* residual) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> tk(t_k), tem(t_em);
    const Eigen::Map<const Eigen::Quaternion<T>> qk(q_k), qem(q_em);
    const Eigen::Matrix<T, 3, 1> r = qem * (qk * a.cast<T>() + tk) + tem - enu.cast<T>();
    for (int i = 0; i < 3; ++i) residual[i] = r[i] * T(inv_sigma[i]);
    return true;
  }
  Eigen::Vector3d a, enu, inv_sigma;
};

}  // namespace forestinv::odometry
