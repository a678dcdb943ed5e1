#pragma once
// The centre line of a stem: a straight leaning line from the ground point
// plus a smooth lateral bow (sweep), parametrised by t along the lean
// direction and measurable by arc length (breast height is 1.3 m of arc
// length from the ground along this line).
#include <Eigen/Core>
#include <vector>

namespace forestinv::sim {

class StemAxis {
 public:
  // base_m: axis point at the ground. direction: unit lean direction.
  // length_m: extent along `direction` to the top. sweep_m: largest lateral
  // offset (at mid-length) towards sweep_direction, which is made
  // perpendicular to `direction`.
  StemAxis(const Eigen::Vector3d& base_m, const Eigen::Vector3d& direction, double length_m, double sweep_m,
           const Eigen::Vector3d& sweep_direction);

  // The axis continues straight below the ground (t < 0) and above the top.
  Eigen::Vector3d PointAt(double t) const;
  Eigen::Vector3d TangentAt(double t) const;  // unit
  // Arc length from the ground point (t = 0) to t, negative below ground.
  double ArcLengthAt(double t) const;
  double ParamAtArcLength(double s_m) const;
  // The parameter where the axis reaches height_m above the base point.
  double ParamAtHeight(double height_m) const;
  double LengthParam() const { return length_m_; }
  double ArcLength() const { return ArcLengthAt(length_m_); }
  const Eigen::Vector3d& Base() const { return base_m_; }
  const Eigen::Vector3d& Direction() const { return direction_; }

 private:
  double Bow(double t) const;       // lateral offset (m)
  double BowSlope(double t) const;  // d Bow / dt

  Eigen::Vector3d base_m_, direction_, sweep_direction_;
  double length_m_, sweep_m_;
  // Arc length tabulated at t = k · kStep over [0, length]; beyond, |dp/dt| = 1.
  std::vector<double> arc_table_;
};

}  // namespace forestinv::sim
