#include "ibvs/features/interaction.hpp"

#include <cassert>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

namespace ibvs {

void stack_interaction(const VecX& s, const VecX& Z, MatX6& L) {
  const Eigen::Index n = Z.size();
  assert(s.size() == 2 * n && L.rows() == 2 * n);
  for (Eigen::Index i = 0; i < n; ++i)
    L.middleRows<2>(2 * i) = interaction_matrix(s[2 * i], s[2 * i + 1], Z[i]);
}

double condition_number(const MatX6& L) {
  // lazyProduct: coefficient-wise, so Eigen does not treat the dynamic inner
  // size as a GEMM (which may take a heap workspace).
  const Mat6 A = L.transpose().lazyProduct(L);
  const Eigen::SelfAdjointEigenSolver<Mat6> eig(A, Eigen::EigenvaluesOnly);
  const Vec6& lambda = eig.eigenvalues();  // ascending
  if (!(lambda[0] > 0)) return std::numeric_limits<double>::infinity();
  return std::sqrt(lambda[5] / lambda[0]);
}

void project(const Points3& X_c, VecX& s, VecX& Z) {
  const Eigen::Index n = X_c.cols();
  assert(s.size() == 2 * n && Z.size() == n);
  for (Eigen::Index i = 0; i < n; ++i) {
    Z[i] = X_c(2, i);
    s[2 * i] = X_c(0, i) / Z[i];
    s[2 * i + 1] = X_c(1, i) / Z[i];
  }
}

}  // namespace ibvs
