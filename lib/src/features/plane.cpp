#include "ibvs/features/plane.hpp"

#include <Eigen/Cholesky>

namespace ibvs {

Vec3 inverse_depth_plane(const VecX& s, const VecX& z) {
  Mat3 A = Mat3::Zero();
  Vec3 b = Vec3::Zero();
  double mean = 0;
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    const Vec3 r(s[2 * i], s[2 * i + 1], 1.0);
    A.noalias() += r * r.transpose();
    b += r / z[i];
    mean += 1 / z[i];
  }
  const Eigen::LDLT<Mat3> ldlt(A);
  // Points nearly on one image line leave A singular: no tilt can be told.
  if (z.size() >= 3 && ldlt.info() == Eigen::Success && ldlt.isPositive() &&
      ldlt.vectorD().minCoeff() > 1e-12 * ldlt.vectorD().maxCoeff())
    return ldlt.solve(b);
  return {0, 0, z.size() ? mean / static_cast<double>(z.size()) : 1.0};
}

}  // namespace ibvs
