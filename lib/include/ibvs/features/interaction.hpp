#pragma once
// Point features s = (x, y) = (X/Z, Y/Z) and their interaction matrix.
#include "ibvs/types.hpp"

namespace ibvs {

/// Interaction matrix of one point (spec; Chaumette & Hutchinson 2006, eq. 11):
/// ds/dt = L(x, y, Z) v for a camera twist v = (vx, vy, vz, wx, wy, wz).
inline Mat26 interaction_matrix(double x, double y, double Z) {
  const double iz = 1.0 / Z;
  Mat26 L;
  L << -iz, 0, x * iz, x * y, -(1 + x * x), y,  //
      0, -iz, y * iz, 1 + y * y, -x * y, -x;
  return L;
}

/// Stacks the 2N x 6 matrix for features s = (x0, y0, x1, y1, ...) and depths Z.
/// L must already have 2N rows; nothing is allocated.
void stack_interaction(const VecX& s, const VecX& Z, MatX6& L);

/// 2-norm condition number sigma_max / sigma_min of a 2N x 6 matrix, as the
/// square root of the eigenvalue ratio of the 6x6 L^T L (fixed size: nothing is
/// allocated). Infinite when L is numerically rank-deficient (lambda_min <= 0).
/// Squaring resolves sigma_min only down to about 1e-8 sigma_max: values above
/// ~1e6 (where pinv starts truncating) are indicative, not exact.
double condition_number(const MatX6& L);

/// Normalized features of camera-frame points: s = (x0, y0, ...), Z = depths.
void project(const Points3& X_c, VecX& s, VecX& Z);

}  // namespace ibvs
