#include "ibvs/features/interaction.hpp"

#include <cassert>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

namespace ibvs {

void stack_interaction(const VecX& s, const VecX& Z, MatX6& L) {
  const Eigen::Index n = Z.size();
  assert(s.size() == 2 * n && L.rows() == 2 * n);
  // interaction_matrix()'s entries, written straight into L's columns (a Mat26
  // temporary and its block copy cost three times as much).
  const Eigen::Index m = 2 * n;
  double* c = L.data();  // column-major: L(r, j) = c[j m + r]
  for (Eigen::Index i = 0; i < n; ++i) {
    const double x = s[2 * i], y = s[2 * i + 1], iz = 1.0 / Z[i];
    double* r = c + 2 * i;
    r[0] = -iz, r[1] = 0;
    r[m] = 0, r[m + 1] = -iz;
    r[2 * m] = x * iz, r[2 * m + 1] = y * iz;
    r[3 * m] = x * y, r[3 * m + 1] = 1 + y * y;
    r[4 * m] = -(1 + x * x), r[4 * m + 1] = -x * y;
    r[5 * m] = y, r[5 * m + 1] = -x;
  }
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
