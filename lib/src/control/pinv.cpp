#include "ibvs/control/pinv.hpp"

#include <cmath>

namespace ibvs {

Mat6X pinv(const MatX6& L, double threshold) {
  // Thin U/V need a dynamic column count in Eigen's JacobiSVD (it asserts otherwise).
  Eigen::JacobiSVD<MatX> svd(MatX(L), Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& sv = svd.singularValues();
  const double cut = threshold * (sv.size() ? sv[0] : 0.0);
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(sv.size());
  for (Eigen::Index i = 0; i < sv.size(); ++i)
    if (sv[i] > cut) inv[i] = 1.0 / sv[i];
  return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
}

PinvSolver::PinvSolver(Eigen::Index rows)
    : svd_(rows, 6, Eigen::ComputeThinU | Eigen::ComputeThinV), L_(rows, 6) {}

namespace {

/// Inverse of a symmetric 3x3 matrix (upper triangle read) by cofactors, with
/// its leading principal minors m00, m00 m11 - m01^2 and det checked positive.
bool inverse_spd3(const Mat3& M, Mat3& Mi) {
  const double c00 = M(1, 1) * M(2, 2) - M(1, 2) * M(1, 2);
  const double c01 = M(0, 2) * M(1, 2) - M(0, 1) * M(2, 2);
  const double c02 = M(0, 1) * M(1, 2) - M(0, 2) * M(1, 1);
  const double c11 = M(0, 0) * M(2, 2) - M(0, 2) * M(0, 2);
  const double c12 = M(0, 1) * M(0, 2) - M(0, 0) * M(1, 2);
  const double c22 = M(0, 0) * M(1, 1) - M(0, 1) * M(0, 1);
  const double det = M(0, 0) * c00 + M(0, 1) * c01 + M(0, 2) * c02;
  if (!(M(0, 0) > 0 && c22 > 0 && det > 0)) return false;
  const double id = 1.0 / det;
  Mi(0, 0) = c00 * id, Mi(0, 1) = c01 * id, Mi(0, 2) = c02 * id;
  Mi(1, 0) = Mi(0, 1), Mi(1, 1) = c11 * id, Mi(1, 2) = c12 * id;
  Mi(2, 0) = Mi(0, 2), Mi(2, 1) = Mi(1, 2), Mi(2, 2) = c22 * id;
  return true;
}

/// Upper triangle of A = L^T L and g = L^T b, summed over the rows in order
/// (fixed-size inner work; Eigen's general product would treat the dynamic
/// inner size as a large GEMM). The lower triangle is left as it was.
void normal_equations(const MatX6& L, const VecX& b, Mat6& A, Vec6& g) {
  const Eigen::Index m = L.rows();
  const double* c = L.data();  // column-major: L(r, j) = c[j m + r]
  double a[6][6] = {}, h[6] = {};
  for (Eigen::Index r = 0; r < m; ++r) {
    double l[6];
    for (int j = 0; j < 6; ++j) l[j] = c[j * m + r];
    for (int i = 0; i < 6; ++i) {
      for (int j = i; j < 6; ++j) a[i][j] += l[i] * l[j];
      h[i] += b[r] * l[i];
    }
  }
  for (int i = 0; i < 6; ++i) {
    for (int j = i; j < 6; ++j) A(i, j) = a[i][j];
    g[i] = h[i];
  }
}

/// L^T (b - L x): the residual of the normal equations taken on L itself.
Vec6 residual_normal(const MatX6& L, const VecX& b, const Vec6& x) {
  const Eigen::Index m = L.rows();
  const double* c = L.data();
  double h[6] = {};
  for (Eigen::Index r = 0; r < m; ++r) {
    double l[6];
    for (int j = 0; j < 6; ++j) l[j] = c[j * m + r];
    double res = b[r];
    for (int j = 0; j < 6; ++j) res -= l[j] * x[j];
    for (int j = 0; j < 6; ++j) h[j] += res * l[j];
  }
  return Vec6(h[0], h[1], h[2], h[3], h[4], h[5]);
}

/// Cholesky A = C C^T of a 6x6 SPD matrix and the inverse of C, by plain loops
/// (Eigen's solve against the identity takes its blocked path: slower here).
/// Returns false when A is not numerically positive definite.
bool cholesky_inverse_factor(const Mat6& A, Mat6& Ci) {
  Mat6 C = Mat6::Zero();
  for (int j = 0; j < 6; ++j) {
    double d = A(j, j);
    for (int k = 0; k < j; ++k) d -= C(j, k) * C(j, k);
    if (!(d > 0)) return false;
    C(j, j) = std::sqrt(d);
    for (int i = j + 1; i < 6; ++i) {
      double s = A(i, j);
      for (int k = 0; k < j; ++k) s -= C(i, k) * C(j, k);
      C(i, j) = s / C(j, j);
    }
  }
  Ci.setZero();
  for (int j = 0; j < 6; ++j) {
    Ci(j, j) = 1.0 / C(j, j);
    for (int i = j + 1; i < 6; ++i) {
      double s = 0;
      for (int k = j; k < i; ++k) s += C(i, k) * Ci(k, j);
      Ci(i, j) = -s / C(i, i);
    }
  }
  return true;
}

/// The certificate: sigma_min^2 >= lo and sigma_max^2 <= hi with lo > threshold^2 hi.
bool certified(double lo, double hi) { return std::isfinite(lo) && lo > kPinvThreshold * kPinvThreshold * hi; }

}  // namespace

namespace {

/// inverse_spd6, also giving trace(P^-1) for the accuracy bound.
bool inverse_blocks(const Mat6& A, Mat6& Ai, double& trace_Pi) {
  Mat3 P, S, Pi, Ti;
  P = A.topLeftCorner<3, 3>();
  S = A.bottomRightCorner<3, 3>();
  const Mat3 Q = A.topRightCorner<3, 3>();
  if (!inverse_spd3(P, Pi)) return false;
  const Mat3 K = Pi * Q;
  // Upper triangle of T = S - Q^T K (symmetric: Q^T P^-1 Q).
  Mat3 T;
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) T(i, j) = S(i, j) - Q.col(i).dot(K.col(j));
  if (!inverse_spd3(T, Ti)) return false;
  const Mat3 KTi = K * Ti;
  Ai.topLeftCorner<3, 3>() = Pi + KTi * K.transpose();
  Ai.topRightCorner<3, 3>() = -KTi;
  Ai.bottomLeftCorner<3, 3>() = -KTi.transpose();
  Ai.bottomRightCorner<3, 3>() = Ti;
  trace_Pi = Pi.trace();
  return true;
}

// The block inverse's error, measured on random SPD matrices (docs/performance.md):
// ||Ai - A^-1||_F <= ~10 eps cond(A) cond(P) ||A^-1||_F, against ~eps cond(A) for
// Cholesky. trace(M) trace(M^-1) >= cond(M) for SPD M, so
// trace(A) trace(A^-1) trace(P) trace(P^-1) <= kBlockCondLimit keeps that
// error delta below ~2e-7, and one refinement step takes x's error from
// delta |x| to about delta^2 |x| (5e-14) plus the rounding floor the
// Cholesky path has too. The certificate's trace(A) trace(A^-1) < 1e12 is
// implied (trace(P) trace(P^-1) >= 9). The shipped scenes stay below 3e7.
constexpr double kBlockCondLimit = 1e8;
// A refinement step larger than this (max norms, relative to x) means the bound
// above did not hold: the general path is taken instead.
constexpr double kBlockStepLimit = 1e-6;

}  // namespace

bool inverse_spd6(const Mat6& A, Mat6& Ai) {
  double trace_Pi;
  return inverse_blocks(A, Ai, trace_Pi);
}

int PinvSolver::solve(const MatX6& L, const VecX& b, Vec6& x) {
  Mat6 A, Ai;
  Vec6 g;
  double trace_Pi;
  normal_equations(L, b, A, g);
  const double trace_P = A(0, 0) + A(1, 1) + A(2, 2);
  if (inverse_blocks(A, Ai, trace_Pi) && A.trace() * Ai.trace() * trace_P * trace_Pi <= kBlockCondLimit) {
    x.noalias() = Ai * g;
    const Vec6 dx = Ai * residual_normal(L, b, x);  // one refinement step
    x += dx;
    if (dx.cwiseAbs().maxCoeff() <= kBlockStepLimit * x.cwiseAbs().maxCoeff()) {
      used_svd_ = false;
      used_blocks_ = true;
      return 6;
    }
  }
  return solve_general(L, b, x);
}

int PinvSolver::solve_general(const MatX6& L, const VecX& b, Vec6& x) {
  used_blocks_ = false;
  // A = L^T L and g = L^T b as a sum of fixed-size rank-1 updates, row by row.
  Mat6 A = Mat6::Zero();
  Vec6 g = Vec6::Zero();
  for (Eigen::Index r = 0; r < L.rows(); ++r) {
    const Vec6 l = L.row(r).transpose();
    A.noalias() += l * l.transpose();
    g += b[r] * l;
  }
  Mat6 Ci;  // A^-1 = Ci^T Ci, so trace(A^-1) = ||Ci||_F^2
  if (cholesky_inverse_factor(A, Ci) && certified(1.0 / Ci.squaredNorm(), A.trace())) {
    x.noalias() = Ci.transpose() * (Ci * g);
    Vec6 Ltr = Vec6::Zero();  // one refinement step on the true residual: L^T (b - L x)
    for (Eigen::Index r = 0; r < L.rows(); ++r) {
      const Vec6 l = L.row(r).transpose();
      Ltr += (b[r] - l.dot(x)) * l;
    }
    x.noalias() += Ci.transpose() * (Ci * Ltr);
    used_svd_ = false;
    return 6;
  }
  return solve_svd(L, b, x);
}

int PinvSolver::solve_svd(const MatX6& L, const VecX& b, Vec6& x) {
  used_svd_ = true;
  L_ = L;  // same size as allocated: no allocation
  svd_.compute(L_);
  const auto& sv = svd_.singularValues();
  const double cut = kPinvThreshold * sv[0];
  int rank = 0;
  x.setZero();
  for (Eigen::Index i = 0; i < 6; ++i) {
    if (!(sv[i] > cut)) break;
    x += (svd_.matrixU().col(i).dot(b) / sv[i]) * svd_.matrixV().col(i);
    ++rank;
  }
  return rank;
}

}  // namespace ibvs
