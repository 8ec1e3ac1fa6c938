#include "ibvs/geometry/se3.hpp"

#include <Eigen/Geometry>

#include "ibvs/geometry/so3.hpp"

namespace ibvs {

SE3 SE3::exp(const Twist& xi) {
  // R = I + sinc W + mcosc W^2, t = V v with V = I + mcosc W + msinc W^2 (Barfoot, eq. 7.86),
  // written out with W^2 = w w^T - |w|^2 I (diagonal as -(sum of the other two squares),
  // free of cancellation) and W^2 v = w x (w x v): a third of the products of 3x3 matrices.
  const Vec3 v = xi.head<3>();
  const Vec3 w = xi.tail<3>();
  const so3::Coefficients c = so3::coefficients(w.norm());
  const double x = w.x(), y = w.y(), z = w.z();
  const double xx = x * x, yy = y * y, zz = z * z, xy = x * y, xz = x * z, yz = y * z;
  const double sx = c.sinc * x, sy = c.sinc * y, sz = c.sinc * z, m = c.mcosc;
  Mat3 R;
  R << 1 - m * (yy + zz), m * xy - sz, m * xz + sy,  //
      m * xy + sz, 1 - m * (xx + zz), m * yz - sx,   //
      m * xz - sy, m * yz + sx, 1 - m * (xx + yy);
  const Vec3 wv = w.cross(v);
  const Vec3 t = v + c.mcosc * wv + c.msinc * w.cross(wv);
  return {R, t};
}

Twist SE3::log() const {
  const Vec3 w = so3::log(R_);
  Twist xi;
  xi << so3::left_jacobian_inverse(w) * t_, w;
  return xi;
}

Vec3 SE3::thetau() const { return so3::log(R_); }

Mat4 SE3::matrix() const {
  Mat4 M = Mat4::Identity();
  M.topLeftCorner<3, 3>() = R_;
  M.topRightCorner<3, 1>() = t_;
  return M;
}

}  // namespace ibvs
