// The truncated pseudo-inverse: ibvs::pinv (SVD) and PinvSolver (fast
// Cholesky path or SVD) against a pseudo-inverse known by construction,
// A = U diag(s) V^T => A+ = V diag(1/s, kept) U^T, and against the four
// Moore-Penrose conditions; the 1e-6 threshold; geometric rank deficiency.
#include <catch2/catch.hpp>

#include <cmath>
#include <ios>
#include <limits>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/QR>

#include "ibvs/control/pinv.hpp"
#include "ibvs/features/interaction.hpp"
#include "ibvs/random/rng.hpp"
#include "support/random_matrix.hpp"

using namespace ibvs;
using ibvs::test::norm2;
using ibvs::test::random_gaussian;
using ibvs::test::random_orthonormal;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

/// A = U diag(s) V^T with known factors, and its exact truncated pseudo-inverse.
struct Known {
  MatX6 A;
  MatX6 Ar;         // A with the dropped singular values set to 0: pinv(A) is its Moore-Penrose inverse
  Mat6X Aplus;      // V diag(1/s_i for s_i > 1e-6 s_max) U^T
  double cond = 1;  // s_max / smallest kept s: the accuracy scale
  int rank = 0;
};

Known make(Rng& rng, Eigen::Index rows, const Vec6& s) {
  const MatX U = random_orthonormal(rng, rows, 6);
  const MatX V = random_orthonormal(rng, 6, 6);
  Known k;
  k.A = U * s.asDiagonal() * V.transpose();
  Vec6 inv = Vec6::Zero();
  const double smax = s.maxCoeff();
  double smin_kept = smax;
  for (int i = 0; i < 6; ++i)
    if (s[i] > kPinvThreshold * smax) {
      inv[i] = 1 / s[i];
      smin_kept = std::min(smin_kept, s[i]);
      ++k.rank;
    }
  k.Aplus = V * inv.asDiagonal() * U.transpose();
  Vec6 kept = s;
  for (int i = 0; i < 6; ++i)
    if (inv[i] == 0) kept[i] = 0;
  k.Ar = U * kept.asDiagonal() * V.transpose();
  k.cond = smax / smin_kept;
  return k;
}

/// The matrix PinvSolver applies, column by column (solve for each unit vector).
Mat6X solver_matrix(PinvSolver& solver, const MatX6& A, bool* used_svd = nullptr, int* rank = nullptr) {
  const Eigen::Index m = A.rows();
  Mat6X P(6, m);
  VecX b(m);
  Vec6 x;
  for (Eigen::Index i = 0; i < m; ++i) {
    b.setZero();
    b[i] = 1;
    const int r = solver.solve(A, b, x);
    if (rank) *rank = r;
    if (used_svd) *used_svd = solver.last_used_svd();
    P.col(i) = x;
  }
  return P;
}

/// The four Moore-Penrose conditions, each relative to the size of its terms.
/// A backward-stable pseudo-inverse has |dP| <= c cond eps |P| (Wedin), so
/// A P A - A = A dP A, P A P - P and A P - (A P)^T stay near cond eps (an SVD
/// meets all four at a few cond eps). P A - (P A)^T = dP A - (dP A)^T is only
/// bounded by c cond^2 eps for a solver that is stable in norm but not along
/// the singular directions, like the normal equations of the fast path.
void check_moore_penrose(const char* what, const MatX6& A, const Mat6X& P, double cond, bool normal_equations = false) {
  const double nA = norm2(A), nP = norm2(P);
  const double tol = 200 * kEps * cond;
  const MatX AP = A * P;
  const Mat6 PA = P * A;
  const double r1 = norm2(A * P * A - A) / nA, r2 = norm2(P * A * P - P) / nP;
  const double r3 = norm2(AP - AP.transpose()), r4 = norm2(PA - PA.transpose());
  INFO(what << ": cond " << cond << std::scientific << ", |APA - A|/|A| " << r1 << ", |PAP - P|/|P| " << r2
            << ", |AP - (AP)^T| " << r3 << ", |PA - (PA)^T| " << r4 << ", tol " << tol);
  CHECK(r1 <= tol);
  CHECK(r2 <= tol);
  CHECK(r3 <= tol);
  CHECK(r4 <= (normal_equations ? tol * cond : tol));
}

/// Rank-deficient matrices from geometry: L of points where distinct points are too few or collinear.
MatX6 interaction_of(const std::vector<Vec3>& X_c) {
  const auto n = static_cast<Eigen::Index>(X_c.size());
  Points3 X(3, n);
  for (Eigen::Index i = 0; i < n; ++i) X.col(i) = X_c[static_cast<std::size_t>(i)];
  VecX s(2 * n), Z(n);
  project(X, s, Z);
  MatX6 L(2 * n, 6);
  stack_interaction(s, Z, L);
  return L;
}

/// The twist of a rotation about the line through p with direction d
/// (camera frame): every point of the line stays fixed, so its image does not move.
Twist rotation_about_line(const Vec3& p, const Vec3& d) {
  Twist xi;
  xi << p.cross(d), d;  // velocity of a point X: v + w x X = p x d + d x X = d x (X - p)
  return xi;
}

}  // namespace

TEST_CASE("pinv of full-rank and ill-conditioned matrices matches the known pseudo-inverse", "[pinv]") {
  Rng rng(41, 0);
  const std::vector<double> spreads = {1, 1e-2, 1e-5, 2e-6, 1.2e-6};
  for (double spread : spreads) {
    for (Eigen::Index rows : {6, 8, 12}) {
      for (int rep = 0; rep < 10; ++rep) {
        // Singular values log-spaced from s_max down to s_max * spread.
        const double smax = std::exp(rng.uniform(-3, 3));
        Vec6 s;
        for (int i = 0; i < 6; ++i) s[i] = smax * std::pow(spread, i / 5.0);
        const Known k = make(rng, rows, s);
        INFO("rows " << rows << ", spread " << spread << ", cond " << k.cond);
        REQUIRE(k.rank == 6);
        const double nP = norm2(k.Aplus);
        const Mat6X P = pinv(k.A);
        // Wedin: a rank-preserving perturbation E moves A+ by at most ~3 |A+|^2 |E|.
        CHECK(norm2(P - k.Aplus) <= 100 * kEps * k.cond * nP);
        check_moore_penrose("pinv", k.Ar, P, k.cond);

        PinvSolver solver(rows);
        bool used_svd = true;
        int rank = 0;
        const Mat6X Ps = solver_matrix(solver, k.A, &used_svd, &rank);
        CHECK(rank == 6);
        CHECK(norm2(Ps - k.Aplus) <= 100 * kEps * k.cond * nP);
        check_moore_penrose("PinvSolver", k.Ar, Ps, k.cond, !used_svd);
        if (spread >= 1e-5) CHECK_FALSE(used_svd);  // certified well above the threshold: fast path

        // A random right-hand side (with a residual when rows > 6).
        VecX b(rows);
        for (Eigen::Index i = 0; i < rows; ++i) b[i] = rng.normal();
        Vec6 x;
        solver.solve(k.A, b, x);
        CHECK((x - k.Aplus * b).norm() <= 100 * kEps * k.cond * nP * b.norm());
        CHECK((x - P * b).norm() <= 100 * kEps * k.cond * nP * b.norm());
      }
    }
  }
}

TEST_CASE("pinv drops singular values just below 1e-6 of the largest and keeps those just above",
          "[pinv]") {
  Rng rng(42, 0);
  for (Eigen::Index rows : {6, 8, 10}) {
    for (int dropped = 1; dropped <= 3; ++dropped) {
      for (double side : {1 - 1e-6, 1 + 1e-6}) {
        const double smax = std::exp(rng.uniform(-2, 2));
        Vec6 s;
        for (int i = 0; i < 6; ++i) s[i] = smax * std::pow(0.1, i / 5.0);  // well above the cut
        for (int i = 6 - dropped; i < 6; ++i) s[i] = side * kPinvThreshold * smax;
        const Known k = make(rng, rows, s);
        const int expected_rank = side < 1 ? 6 - dropped : 6;
        INFO("rows " << rows << ", values at " << side << " * 1e-6 * s_max: " << dropped);
        REQUIRE(k.rank == expected_rank);
        const double nP = norm2(k.Aplus);
        const Mat6X P = pinv(k.A);
        // Dropped: the gap to the kept values is 1e5, so the truncated inverse is well conditioned.
        CHECK(norm2(P - k.Aplus) <= 100 * kEps * k.cond * nP);
        PinvSolver solver(rows);
        bool used_svd = false;
        int rank = 0;
        const Mat6X Ps = solver_matrix(solver, k.A, &used_svd, &rank);
        CHECK(rank == expected_rank);
        CHECK(used_svd);  // no certificate that far down
        CHECK(norm2(Ps - k.Aplus) <= 100 * kEps * k.cond * nP);
        check_moore_penrose("PinvSolver", k.Ar, Ps, k.cond);
      }
    }
  }
}

TEST_CASE("pinv of exactly rank-deficient matrices (rank 3, 4, 5)", "[pinv]") {
  Rng rng(43, 0);
  for (int rank = 3; rank <= 5; ++rank) {
    for (Eigen::Index rows : {6, 8, 12}) {
      for (int rep = 0; rep < 5; ++rep) {
        Vec6 s = Vec6::Zero();
        for (int i = 0; i < rank; ++i) s[i] = std::exp(rng.uniform(-2, 2));
        const Known k = make(rng, rows, s);
        INFO("rank " << rank << ", rows " << rows);
        REQUIRE(k.rank == rank);
        const double nP = norm2(k.Aplus);
        const Mat6X P = pinv(k.A);
        CHECK(norm2(P - k.Aplus) <= 100 * kEps * k.cond * nP);
        check_moore_penrose("pinv", k.Ar, P, k.cond);
        PinvSolver solver(rows);
        bool used_svd = false;
        int got_rank = 0;
        const Mat6X Ps = solver_matrix(solver, k.A, &used_svd, &got_rank);
        CHECK(got_rank == rank);
        CHECK(used_svd);
        CHECK(norm2(Ps - k.Aplus) <= 100 * kEps * k.cond * nP);
        check_moore_penrose("PinvSolver", k.Ar, Ps, k.cond);
      }
    }
  }
}

TEST_CASE("pinv of interaction matrices made singular by the scene", "[pinv]") {
  // Three collinear points: the rotation about their line fixes them all, so
  // it spans the kernel (rank 5). Two distinct points (rows duplicated): rank 4.
  // One point four times: rank 2.
  const Vec3 p(0.1, -0.05, 1.0), d = Vec3(0.6, 0.3, 0.2).normalized();
  struct Case {
    std::vector<Vec3> X;
    int rank;
    Twist kernel;  // a known null vector
  };
  const Vec3 q(-0.2, 0.15, 1.3);
  const std::vector<Case> cases = {
      {{p, p + 0.3 * d, p - 0.2 * d}, 5, rotation_about_line(p, d)},
      {{p, p + 0.3 * d, p - 0.2 * d, p + 0.5 * d}, 5, rotation_about_line(p, d)},
      {{p, q, p, q}, 4, rotation_about_line(p, (q - p).normalized())},
      {{p, q, q}, 4, rotation_about_line(p, (q - p).normalized())},
      {{p, p, p, p}, 2, rotation_about_line(p, Vec3::UnitX())},
  };
  Rng rng(44, 0);
  for (const Case& c : cases) {
    const MatX6 L = interaction_of(c.X);
    INFO("points " << c.X.size() << ", expected rank " << c.rank);
    REQUIRE((L * c.kernel).norm() < 1e-14);  // the derivation above
    PinvSolver solver(L.rows());
    bool used_svd = false;
    int rank = 0;
    const Mat6X Ps = solver_matrix(solver, L, &used_svd, &rank);
    CHECK(rank == c.rank);
    CHECK(used_svd);
    const Mat6X P = pinv(L);
    const Eigen::JacobiSVD<MatX> svd(L);
    const double cond = svd.singularValues()[0] / svd.singularValues()[c.rank - 1];
    check_moore_penrose("pinv", L, P, cond);
    check_moore_penrose("PinvSolver", L, Ps, cond);
    CHECK(norm2(P - Ps) <= 100 * kEps * cond * norm2(P));
    // Minimum norm: the solution has no component along the kernel;
    // least squares: the residual is orthogonal to the range.
    VecX b(L.rows());
    for (Eigen::Index i = 0; i < b.size(); ++i) b[i] = rng.normal();
    Vec6 x;
    solver.solve(L, b, x);
    CHECK(std::abs(x.dot(c.kernel)) <= 1e-12 * x.norm() * c.kernel.norm());
    CHECK((L.transpose() * (L * x - b)).norm() <= 1e-12 * norm2(L) * b.norm() * cond);
  }
}

TEST_CASE("PinvSolver fast path and SVD path agree on interaction matrices", "[pinv]") {
  Rng rng(45, 0);
  for (int rep = 0; rep < 200; ++rep) {
    const int n = 3 + rep % 4;
    std::vector<Vec3> X;
    for (int i = 0; i < n; ++i) X.emplace_back(rng.uniform(-0.5, 0.5), rng.uniform(-0.4, 0.4), rng.uniform(0.5, 3));
    const MatX6 L = interaction_of(X);
    const Eigen::JacobiSVD<MatX> svd(L);
    const double cond = svd.singularValues()[0] / svd.singularValues()[5];
    VecX b(2 * n);
    for (Eigen::Index i = 0; i < b.size(); ++i) b[i] = rng.normal();
    PinvSolver solver(2 * n);
    Vec6 x;
    const int rank = solver.solve(L, b, x);
    INFO("n " << n << ", cond " << cond << ", svd " << solver.last_used_svd());
    CHECK(rank == 6);
    const Mat6X P = pinv(L);
    CHECK((x - P * b).norm() <= 100 * kEps * cond * norm2(P) * b.norm());
    if (cond < 1e4) CHECK_FALSE(solver.last_used_svd());
  }
}
