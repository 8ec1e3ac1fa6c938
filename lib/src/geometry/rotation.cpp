#include "ibvs/geometry/rotation.hpp"

#include <cmath>

#include <Eigen/Geometry>

#include "ibvs/geometry/so3.hpp"

namespace ibvs::rotation {

Mat3 from_thetau(const Vec3& tu) { return so3::exp(tu); }
Vec3 to_thetau(const Mat3& R) { return so3::log(R); }

Mat3 from_rpy(const Vec3& rpy) {
  using Eigen::AngleAxisd;
  return (AngleAxisd(rpy.z(), Vec3::UnitZ()) * AngleAxisd(rpy.y(), Vec3::UnitY()) *
          AngleAxisd(rpy.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

Vec3 to_rpy(const Mat3& R) {
  // R(2,0) = -sin(pitch), R(2,1) = cos(p) sin(roll), R(2,2) = cos(p) cos(roll).
  using Eigen::AngleAxisd;
  const double cp = std::hypot(R(2, 1), R(2, 2));
  const double pitch = std::atan2(-R(2, 0), cp);
  // At the lock only roll -/+ yaw is defined: roll is set to 0 and yaw takes it all.
  const double roll = cp > 1e-12 ? std::atan2(R(2, 1), R(2, 2)) : 0.0;
  // Yaw from what is left, Rz(yaw) = R Rx(roll)^T Ry(pitch)^T, whose entries are O(1):
  // backward stable even next to the lock, where R(1,0), R(0,0) are O(cos pitch).
  const Mat3 Z = R * (AngleAxisd(pitch, Vec3::UnitY()) * AngleAxisd(roll, Vec3::UnitX())).toRotationMatrix().transpose();
  return {roll, pitch, std::atan2(Z(1, 0), Z(0, 0))};
}

Mat3 from_quaternion(const Vec4& wxyz) {
  // The squared norm of [1e308, 1e308, 0, 0] overflows to inf, which makes
  // every component 0 and the rotation the identity (and 1e-200 underflows to
  // 0): then divide by the largest |component| first, which puts the norm in
  // [1, 2]. Only then, so that every other input keeps its exact arithmetic.
  const double n2 = wxyz.squaredNorm();
  const double scale = wxyz.cwiseAbs().maxCoeff();
  const Vec4 u = (std::isfinite(n2) && n2 >= 1e-280) || !(scale > 0) || !std::isfinite(scale) ? wxyz : Vec4(wxyz / scale);
  const Eigen::Quaterniond q(u[0], u[1], u[2], u[3]);
  return q.normalized().toRotationMatrix();
}

Vec4 to_quaternion(const Mat3& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return {q.w(), q.x(), q.y(), q.z()};
}

}  // namespace ibvs::rotation
