#pragma once
// Random test matrices drawn from an ibvs::Rng, shared by the pseudo-inverse tests.
#include <Eigen/Dense>

#include "ibvs/random/rng.hpp"
#include "ibvs/types.hpp"

namespace ibvs::test {

/// r x c with independent standard normal entries, column by column.
inline MatX random_gaussian(Rng& rng, Eigen::Index r, Eigen::Index c) {
  MatX M(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) M(i, j) = rng.normal();
  return M;
}

/// r x c with orthonormal columns (Q of a Gaussian matrix).
inline MatX random_orthonormal(Rng& rng, Eigen::Index r, Eigen::Index c) {
  Eigen::HouseholderQR<MatX> qr(random_gaussian(rng, r, c));
  return qr.householderQ() * MatX::Identity(r, c);
}

/// The spectral norm (largest singular value).
inline double norm2(const MatX& M) { return Eigen::JacobiSVD<MatX>(M).singularValues()[0]; }

}  // namespace ibvs::test
