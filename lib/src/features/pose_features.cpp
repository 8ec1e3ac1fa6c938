#include "ibvs/features/pose_features.hpp"

#include <cmath>

#include "ibvs/geometry/so3.hpp"

namespace ibvs {

Mat3 thetau_interaction(const Vec3& tu) {
  Mat3 Lw = so3::hat(tu / 2.0);
  Mat3 U2 = Mat3::Identity();
  const double theta = tu.norm();
  if (theta >= 1e-6) {
    const Mat3 ux = so3::hat(tu / theta);
    const double s2 = so3::sinc(theta / 2.0);
    U2 += (1 - so3::sinc(theta) / (s2 * s2)) * ux * ux;
  }
  return Lw + U2;
}

}  // namespace ibvs
