#pragma once
// Moore-Penrose pseudo-inverse of a 2N x 6 matrix, truncated like ViSP's
// vpMatrix::pseudoInverse(1e-6): singular values below 1e-6 of the largest
// are dropped.
#include <Eigen/SVD>

#include "ibvs/platform/isa.hpp"
#include "ibvs/types.hpp"

namespace ibvs {

inline constexpr double kPinvThreshold = 1e-6;

/// Full pseudo-inverse (6 x 2N) by SVD. Reference implementation; allocates.
Mat6X pinv(const MatX6& L, double threshold = kPinvThreshold);

/// Inverse of a symmetric positive definite 6x6 matrix by 3x3 blocks: with
/// A = [P Q; Q^T S] and the Schur complement T = S - Q^T P^-1 Q,
/// A^-1 = [P^-1 + K T^-1 K^T, -K T^-1; -T^-1 K^T, T^-1], K = P^-1 Q
/// (Golub & Van Loan, 4th ed., sec. 3.2.11). P^-1 and T^-1 by cofactors: two
/// divisions and no square root on the dependency chain (Cholesky has six of
/// each). Reads the upper triangle of A only. Returns false unless every
/// leading principal minor of P and of T is positive (A is then positive
/// definite); Ai is then unspecified.
bool inverse_spd6(const Mat6& A, Mat6& Ai);

/// Solves x = pinv(L) b without allocating, after construction for a row count.
///
/// Fast path: when a cheap bound certifies that every singular value of L is
/// above the threshold, nothing is truncated and pinv(L) b = (L^T L)^-1 L^T b,
/// with one step of iterative refinement (residual taken on L itself), which
/// restores the accuracy lost by squaring the condition. The certificate:
/// sigma_max^2 = lambda_max(A) <= trace(A) and sigma_min^2 = 1/lambda_max(A^-1)
/// >= 1/trace(A^-1) for A = L^T L. Otherwise the truncated SVD. Both give the
/// same x up to rounding: within about cond(L) eps ||pinv(L)|| ||b||
/// (tests/unit/test_pinv.cpp derives the bound).
///
/// solve() takes A^-1 by 3x3 blocks (inverse_spd6), whose error grows like
/// cond(A) cond(P) eps (P the translational 3x3 block; Cholesky's like
/// cond(A) eps), so only where that product, bounded from above by traces,
/// is small enough for the refinement step to bring x to rounding, and the
/// step's size is checked too (lib/src/control/pinv.cpp, docs/performance.md).
/// Otherwise, and whenever the blocks are not certified positive definite, it
/// falls back to solve_general(): the previous method (Cholesky with the same
/// certificate, else the SVD), kept as the reference the fast path is tested
/// against.
class PinvSolver {
 public:
  explicit PinvSolver(Eigen::Index rows);

  /// x = pinv(L) b. Returns the rank used (6 on the fast paths).
  int solve(const MatX6& L, const VecX& b, Vec6& x);
  /// x = pinv(L) b for the point-feature matrix L = stack_interaction(s, Z),
  /// without reading L: L^T L and L^T b from their closed forms in (x, y, 1/Z)
  /// (half the products), then solve()'s block path and refinement (the
  /// residual on L's own entries). Falls back to solve_general() on L, formed
  /// then. Equal to solve() on that L up to rounding.
  int solve_points(const VecX& s, const VecX& Z, const VecX& b, Vec6& x);
  /// The same on one instruction set's path (this CPU must run it: else
  /// std::invalid_argument; avx2 is the generic path). solve_points() takes
  /// isa::best(); every path gives the same bits (tests/unit/test_pinv_fast.cpp).
  int solve_points(const VecX& s, const VecX& Z, const VecX& b, Vec6& x, isa::Isa path);
  /// The same by Cholesky of L^T L under the same certificate, else the SVD.
  int solve_general(const MatX6& L, const VecX& b, Vec6& x);
  /// Whether the last solve needed the SVD (L near rank-deficient).
  bool last_used_svd() const { return used_svd_; }
  /// Whether the last solve() took the block path (false after solve_general()).
  bool last_used_blocks() const { return used_blocks_; }

 private:
  int solve_svd(const MatX6& L, const VecX& b, Vec6& x);
  using FastPath = bool (*)(const VecX&, const VecX&, const VecX&, Vec6&);
  int solve_points(const VecX& s, const VecX& Z, const VecX& b, Vec6& x, FastPath fast);

  Eigen::JacobiSVD<MatX> svd_;  // thin U/V need a dynamic column count
  MatX L_;
  MatX6 L_points_;  // solve_points()' L, formed only on its fallback
  VecX iz_;         // solve_points()' 1 / Z
  bool used_svd_ = false;
  bool used_blocks_ = false;
};

}  // namespace ibvs
