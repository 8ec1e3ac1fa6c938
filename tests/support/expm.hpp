#pragma once
// Test support: the camera motion exp(v h) in long double, independent of the
// library's SE3::exp, for numeric differentiation of features.
#include <Eigen/Core>

#include "ibvs/types.hpp"

namespace ibvs::test {

using LD = long double;
using Mat4L = Eigen::Matrix<LD, 4, 4>;

/// exp of the 4x4 twist matrix by Taylor series (the argument is tiny, so no
/// scaling is needed; 20 terms are exact in long double).
inline Mat4L expm_twist(const Twist& xi) {
  Mat4L M = Mat4L::Zero();
  M(0, 1) = -xi[5], M(0, 2) = xi[4], M(1, 0) = xi[5], M(1, 2) = -xi[3], M(2, 0) = -xi[4], M(2, 1) = xi[3];
  M(0, 3) = xi[0], M(1, 3) = xi[1], M(2, 3) = xi[2];
  Mat4L E = Mat4L::Identity(), term = Mat4L::Identity();
  for (int k = 1; k < 20; ++k) {
    term = term * M / LD(k);
    E += term;
  }
  return E;
}

}  // namespace ibvs::test
