// The block (Schur) fast path of PinvSolver against matrices whose inverse or
// pseudo-inverse is known by construction, against the general path it
// replaced (Cholesky normal equations, else the SVD), and on the ViSP
// trajectories, where the velocity must stay within 1e-13 of the general path's.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/QR>

#include "ibvs/scenario/config.hpp"
#include "ibvs/control/control_law.hpp"
#include "ibvs/control/pinv.hpp"
#include "ibvs/features/interaction.hpp"
#include "ibvs/platform/isa.hpp"
#include "ibvs/random/rng.hpp"
#include "support/random_matrix.hpp"
#include "ibvs/sim/trial.hpp"
#include "support/cli.hpp"

using namespace ibvs;
using ibvs::test::norm2;
using ibvs::test::random_gaussian;
using ibvs::test::random_orthonormal;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

/// Singular values log-spaced from smax down to smax * spread.
Vec6 spread_values(double smax, double spread) {
  Vec6 s;
  for (int i = 0; i < 6; ++i) s[i] = smax * std::pow(spread, i / 5.0);
  return s;
}

/// L of random points in front of the camera (x, y within the usual field of view).
/// Features s and depths Z of n random points in front of the camera.
void random_points(Rng& rng, int n, VecX& s, VecX& Z) {
  Points3 X(3, n);
  for (int i = 0; i < n; ++i) {
    const double z = rng.uniform(0.3, 3);
    const double x = rng.uniform(-0.5, 0.5);
    const double y = rng.uniform(-0.4, 0.4);
    X.col(i) = Vec3(x * z, y * z, z);
  }
  s.resize(2 * n), Z.resize(n);
  project(X, s, Z);
}

MatX6 random_interaction(Rng& rng, int n) {
  VecX s, Z;
  random_points(rng, n, s, Z);
  MatX6 L(2 * n, 6);
  stack_interaction(s, Z, L);
  return L;
}

/// A right-hand side of 2n entries, N(0, 0.1^2) each.
VecX random_rhs(Rng& rng, int n) {
  VecX b(2 * n);
  for (Eigen::Index i = 0; i < b.size(); ++i) b[i] = 0.1 * rng.normal();
  return b;
}

/// sigma_max / sigma_min of L, by the SVD.
double condition(const MatX6& L) {
  const Eigen::JacobiSVD<MatX> svd(L);
  return svd.singularValues()[0] / svd.singularValues()[5];
}

}  // namespace

TEST_CASE("inverse_spd6 matches the inverse known by construction, down to cond 1e12", "[pinv][pinv_fast]") {
  // A = V diag(l) V^T  =>  A^-1 = V diag(1/l) V^T. The block inverse is not
  // backward stable like Cholesky: its error grows like eps cond(A) cond(P)
  // |A^-1| (P the leading 3x3 block; at most ~20 eps cond(A) cond(P) in the
  // 2-norm over 120,000 random cases), which is why solve() takes it only for
  // small cond(A) cond(P).
  Rng rng(51, 0);
  for (double spread : {1.0, 1e-2, 1e-5, 1e-8, 1e-10, 1e-12}) {
    for (int rep = 0; rep < 20; ++rep) {
      const double lmax = std::exp(rng.uniform(-6, 6));
      const Vec6 l = spread_values(lmax, spread);
      const Mat6 V = random_orthonormal(rng, 6, 6);
      const Mat6 A = V * l.asDiagonal() * V.transpose();
      const Mat6 Aknown = V * l.cwiseInverse().asDiagonal() * V.transpose();
      const Eigen::JacobiSVD<MatX> svdP(A.topLeftCorner<3, 3>());
      const double condP = svdP.singularValues()[0] / svdP.singularValues()[2];
      Mat6 Ai;
      INFO("spread " << spread << ", rep " << rep << ", cond(P) " << condP);
      REQUIRE(inverse_spd6(A, Ai));
      const double tol = 50 * kEps * (1 / spread) * condP;
      CHECK(norm2(Ai - Aknown) <= tol * norm2(Aknown));
      CHECK(norm2(Ai - Ai.transpose()) <= tol * norm2(Aknown));
      // trace(A^-1) = sum 1/l: the certificate's lower bound on sigma_min^2.
      CHECK(std::abs(Ai.trace() - l.cwiseInverse().sum()) <= 6 * tol * norm2(Aknown));
    }
  }
}

TEST_CASE("inverse_spd6 refuses matrices that are not positive definite", "[pinv][pinv_fast]") {
  Rng rng(52, 0);
  for (int neg = 0; neg < 6; ++neg) {
    for (int rep = 0; rep < 10; ++rep) {
      Vec6 l = spread_values(1.0, 1e-3);
      l[neg] = -l[neg];  // one negative eigenvalue: indefinite
      const Mat6 V = random_orthonormal(rng, 6, 6);
      const Mat6 A = V * l.asDiagonal() * V.transpose();
      Mat6 Ai;
      INFO("negative eigenvalue " << neg);
      CHECK_FALSE(inverse_spd6(A, Ai));
    }
  }
  // Exactly singular (rank 5, 3) and zero.
  Mat6 Ai;
  for (int rank : {0, 3, 5}) {
    Vec6 l = Vec6::Zero();
    for (int i = 0; i < rank; ++i) l[i] = 1.0 + i;
    const Mat6 V = Mat6::Identity();
    const Mat6 A = V * l.asDiagonal() * V.transpose();
    INFO("rank " << rank);
    CHECK_FALSE(inverse_spd6(A, Ai));
  }
  // The translational block positive but the Schur complement not: P = I, S = Q^T Q.
  Mat6 A = Mat6::Identity();
  const Mat3 Q = random_gaussian(rng, 3, 3);
  A.topRightCorner<3, 3>() = Q;
  A.bottomLeftCorner<3, 3>() = Q.transpose();
  A.bottomRightCorner<3, 3>() = Q.transpose() * Q;  // T = 0
  CHECK_FALSE(inverse_spd6(A, Ai));
}

TEST_CASE("PinvSolver fast path: the known pseudo-inverse, the general path, the same rank decisions",
          "[pinv][pinv_fast]") {
  Rng rng(53, 0);
  for (double spread : {1.0, 1e-2, 1e-4, 1e-5, 2e-6, 1.2e-6, 5e-7, 1e-9}) {
    for (Eigen::Index rows : {6, 8, 12, 20}) {
      for (int rep = 0; rep < 10; ++rep) {
        const double smax = std::exp(rng.uniform(-3, 3));
        const Vec6 s = spread_values(smax, spread);
        const MatX U = random_orthonormal(rng, rows, 6);
        const MatX V = random_orthonormal(rng, 6, 6);
        const MatX6 L = U * s.asDiagonal() * V.transpose();
        // Truncated like ViSP: values at or below 1e-6 s_max dropped.
        Vec6 inv = Vec6::Zero();
        double smin_kept = smax;
        int rank = 0;
        for (int i = 0; i < 6; ++i)
          if (s[i] > kPinvThreshold * smax) inv[i] = 1 / s[i], smin_kept = std::min(smin_kept, s[i]), ++rank;
        const Mat6X Aplus = V * inv.asDiagonal() * U.transpose();
        const double cond = smax / smin_kept, nP = norm2(Aplus);
        VecX b(rows);
        for (Eigen::Index i = 0; i < rows; ++i) b[i] = rng.normal();

        PinvSolver fast(rows), general(rows);
        Vec6 x, xg;
        const int r = fast.solve(L, b, x);
        const int rg = general.solve_general(L, b, xg);
        INFO("rows " << rows << ", spread " << spread << ", cond " << cond << ", fast svd " << fast.last_used_svd()
                     << ", general svd " << general.last_used_svd());
        CHECK(r == rank);
        CHECK(rg == rank);
        CHECK((x - Aplus * b).norm() <= 100 * kEps * cond * nP * b.norm());
        CHECK((x - xg).norm() <= 100 * kEps * cond * nP * b.norm());
        if (spread >= 1e-5) CHECK_FALSE(fast.last_used_svd());  // certified far from the threshold
        if (rank < 6) CHECK(fast.last_used_svd());
        // cond(A) cond(P) <= 1 x 1: the blocks; cond(L) >= 1e4 (cond(A) >= 1e8): never.
        if (spread == 1.0) CHECK(fast.last_used_blocks());
        if (spread <= 1e-4) CHECK_FALSE(fast.last_used_blocks());
        CHECK_FALSE(general.last_used_blocks());
      }
    }
  }
}

TEST_CASE("PinvSolver fast path agrees with the general path on interaction matrices", "[pinv][pinv_fast]") {
  Rng rng(54, 0);
  for (int rep = 0; rep < 500; ++rep) {
    const int n = 3 + rep % 6;
    const MatX6 L = random_interaction(rng, n);
    const VecX b = random_rhs(rng, n);
    const double cond = condition(L);
    PinvSolver fast(2 * n), general(2 * n);
    Vec6 x, xg;
    CHECK(fast.solve(L, b, x) == 6);
    general.solve_general(L, b, xg);
    const Mat6X P = pinv(L);  // SVD: the independent reference
    INFO("n " << n << ", cond " << cond);
    CHECK(fast.last_used_svd() == general.last_used_svd());
    CHECK((x - P * b).norm() <= 100 * kEps * cond * norm2(P) * b.norm());
    CHECK((x - xg).norm() <= 100 * kEps * cond * norm2(P) * b.norm());
  }
}

TEST_CASE("solve_points: the x of solve() on stack_interaction(s, Z), and the SVD's", "[pinv][pinv_fast]") {
  Rng rng(55, 0);
  int blocks = 0;
  for (int rep = 0; rep < 500; ++rep) {
    const int n = 3 + rep % 6;
    VecX s, Z;
    random_points(rng, n, s, Z);
    MatX6 L(2 * n, 6);
    stack_interaction(s, Z, L);
    const VecX b = random_rhs(rng, n);
    const double cond = condition(L);
    PinvSolver points(2 * n), matrix(2 * n);
    Vec6 x, xm;
    CHECK(points.solve_points(s, Z, b, x) == 6);
    matrix.solve(L, b, xm);
    blocks += points.last_used_blocks();
    const Mat6X P = pinv(L);
    INFO("n " << n << ", cond " << cond);
    CHECK(points.last_used_svd() == matrix.last_used_svd());
    CHECK((x - P * b).norm() <= 100 * kEps * cond * norm2(P) * b.norm());
    CHECK((x - xm).norm() <= 100 * kEps * cond * norm2(P) * b.norm());
  }
  CHECK(blocks > 400);  // the closed forms are the path taken, not the fallback
}

TEST_CASE("solve_points: every supported instruction-set path gives the generic path's bits", "[pinv][pinv_fast][isa]") {
  // Random scenes of 1 to 12 points (odd counts take the lane sums' tail), a
  // rank-deficient one (the fallback), and far-off and near depths; a path this
  // CPU lacks is refused.
  Rng rng(56, 0);
  int compared = 0;
  const auto same_bits = [&](const VecX& s, const VecX& Z, const VecX& b) {
    PinvSolver ref(s.size());
    Vec6 x0;
    const int r0 = ref.solve_points(s, Z, b, x0, isa::Isa::generic);
    for (int i = 1; i < isa::kCount; ++i) {
      const auto path = isa::Isa(i);
      PinvSolver solver(s.size());
      Vec6 x = Vec6::Constant(std::numeric_limits<double>::quiet_NaN());
      if (!isa::supported(path)) {
        CHECK_THROWS_AS(solver.solve_points(s, Z, b, x, path), std::invalid_argument);
        continue;
      }
      INFO("path " << isa::name(path) << ", " << Z.size() << " points");
      CHECK(solver.solve_points(s, Z, b, x, path) == r0);
      CHECK(solver.last_used_blocks() == ref.last_used_blocks());
      for (int j = 0; j < 6; ++j) CHECK(std::memcmp(&x[j], &x0[j], sizeof(double)) == 0);
      ++compared;
    }
  };
  for (int rep = 0; rep < 600; ++rep) {
    const int n = 1 + rep % 12;
    VecX s, Z;
    random_points(rng, n, s, Z);
    if (rep % 50 == 0) Z *= 1e3;  // far off: ill-conditioned, the general path
    same_bits(s, Z, random_rhs(rng, n));
  }
  VecX s(6), Z(3), b(6);
  s << -0.1, 0.05, 0.0, 0.05, 0.1, 0.05;  // three collinear points: rank 5
  Z << 1.0, 1.0, 1.0;
  b << 0.01, -0.02, 0.005, 0.01, -0.01, 0.002;
  same_bits(s, Z, b);
  // Which paths were compared depends on the CPU; the default one is the best supported.
  PinvSolver a(6), d(6);
  Vec6 xa, xd;
  a.solve_points(s, Z, b, xa, isa::best());
  d.solve_points(s, Z, b, xd);
  CHECK(std::memcmp(xa.data(), xd.data(), sizeof xa) == 0);
  if (isa::best() != isa::Isa::generic) CHECK(compared > 0);
}

TEST_CASE("solve_points falls back on rank-deficient points like the matrix path", "[pinv][pinv_fast]") {
  // Three collinear points at one depth: L has rank 5 (Chaumette & Hutchinson 2006, sec. IV-A).
  VecX s(6), Z(3);
  s << -0.1, 0.05, 0.0, 0.05, 0.1, 0.05;
  Z << 1.0, 1.0, 1.0;
  MatX6 L(6, 6);
  stack_interaction(s, Z, L);
  VecX b(6);
  b << 0.01, -0.02, 0.005, 0.01, -0.01, 0.002;
  PinvSolver points(6);
  Vec6 x;
  const int rank = points.solve_points(s, Z, b, x);
  CHECK(points.last_used_svd());
  CHECK_FALSE(points.last_used_blocks());
  CHECK(rank == 5);
  CHECK((x - pinv(L) * b).norm() <= 1e-10 * (pinv(L) * b).norm());
}

TEST_CASE("ViSP trajectories: every velocity within 1e-13 of the general path's", "[pinv][pinv_fast][visp]") {
  for (const char* name : {"visp-tutorial-constant", "visp-tutorial-adaptive", "six-points"}) {
    for (const Interaction mode : {Interaction::current, Interaction::desired, Interaction::mean}) {
      Config c = config::load(test::data_path(std::string("visp/") + name + ".json"));
      c.control.interaction = mode;
      Workspace ws(c);
      const TrialSetup setup = TrialSetup::nominal(c);
      Trial t(c, ws, setup);
      PinvSolver general(2 * ws.n);
      double worst = 0;
      int steps = 0, blocks = 0;
      while (t.status() == Status::running && steps < 3000) {
        t.step();
        if (t.rows() != steps + 1) break;  // stopped before computing a velocity
        ++steps;
        blocks += ws.pinv.last_used_blocks();
        // The step left the L_hat and e it used in the workspace.
        const MatX6& L_hat = t.interaction_used();
        CHECK(&L_hat == (mode == Interaction::current ? &ws.L : mode == Interaction::mean ? &ws.L_mean : &ws.L_star));
        Twist v;
        Vec6 x;
        general.solve_general(L_hat, ws.e, x);
        const double lambda = c.control.adaptive ? (*c.control.adaptive)(x.cwiseAbs().maxCoeff()) : c.control.gain;
        v = -lambda * x;
        saturate(v, c.control.max_translation_velocity, c.control.max_rotation_velocity);
        worst = std::max(worst, (v - t.velocity()).cwiseAbs().maxCoeff());
      }
      INFO(name << ", interaction " << static_cast<int>(mode) << ", " << steps << " steps, worst |dv| " << worst);
      CHECK(steps > 50);
      CHECK(blocks == steps);  // the fast path is the one these scenes take, at every step
      CHECK(worst <= 1e-13);
    }
  }
}
