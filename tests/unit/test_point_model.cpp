// The Gaussian point model shared by gpf and ekf: analytic Jacobians against
// central differences (identity, tiny and random motions), eq. (9), the
// process noise and the SPD guard; and the ziggurat normal sampler's moments.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "ibvs/estimation/point_model.hpp"
#include "ibvs/random/ziggurat.hpp"
#include "ibvs/geometry/so3.hpp"

using namespace ibvs;
using namespace ibvs::point_model;

namespace {

/// Central-difference Jacobian of f: R^3 -> R^k at x.
template <int K>
Eigen::Matrix<double, K, 3> numeric(const std::function<Eigen::Matrix<double, K, 1>(const Vec3&)>& f, const Vec3& x,
                                    double h = 1e-6) {
  Eigen::Matrix<double, K, 3> J;
  for (int j = 0; j < 3; ++j) {
    Vec3 d = Vec3::Zero();
    d[j] = h * std::max(1.0, std::abs(x[j]));
    J.col(j) = (f(x + d) - f(x - d)) / (2 * d[j]);
  }
  return J;
}

SE3 motion(const char* regime, Rng& rng) {
  if (std::string(regime) == "identity") return SE3::identity();
  Twist xi;
  for (int j = 0; j < 6; ++j) xi[j] = rng.normal();
  if (std::string(regime) == "tiny") xi *= 1e-8;
  else xi *= 0.3;
  return SE3::exp(xi);
}

}  // namespace

TEST_CASE("back-projection and its Jacobian (paper eq. 9)", "[gpf][ekf][point_model]") {
  const Vec2 s(0.12, -0.07);
  const double Z = 1.3;
  CHECK((backproject(s, Z) - Vec3(0.12 * 1.3, -0.07 * 1.3, 1.3)).norm() < 1e-15);
  const auto f = [&](const Vec3& q) -> Vec3 { return backproject(q.head<2>(), q.z()); };
  const Mat3 Jn = numeric<3>(f, Vec3(s.x(), s.y(), Z));
  CHECK((J_X_sZ(s, Z) - Jn).cwiseAbs().maxCoeff() < 1e-8);
}

TEST_CASE("eq. (9) covariance is J diag(Sigma_x, sigma_Z^2) J^T", "[gpf][ekf][point_model]") {
  const Vec2 s(0.2, 0.1);
  Mat2 Ss = Mat2::Zero();
  Ss(0, 0) = 1e-6, Ss(1, 1) = 4e-6;
  const Gaussian3 g = init(Param::cartesian, s, Ss, 2.0, 0.5);
  // Independent check: the covariance of X = (x Z, y Z, Z) by Monte Carlo would be slow;
  // use the closed form instead: Var(Z) = 0.25, Cov(X, Z) = x Var(Z), Var(X) = Z^2 Var(x) + x^2 Var(Z).
  CHECK(g.cov(2, 2) == Approx(0.25));
  CHECK(g.cov(0, 2) == Approx(0.2 * 0.25));
  CHECK(g.cov(1, 2) == Approx(0.1 * 0.25));
  CHECK(g.cov(0, 0) == Approx(4.0 * 1e-6 + 0.04 * 0.25));
  CHECK(g.cov(1, 1) == Approx(4.0 * 4e-6 + 0.01 * 0.25));
  CHECK(g.cov(0, 1) == Approx(0.2 * 0.1 * 0.25));
  CHECK(is_spd(g.cov));

  const Gaussian3 gi = init(Param::inverse_depth, s, Ss, 2.0, 0.5);
  CHECK(gi.mean.z() == Approx(0.5));
  CHECK(gi.cov(2, 2) == Approx(std::pow(0.5 / 4.0, 2)));  // sigma_rho = sigma_Z / Z^2
  CHECK(depth_sigma(Param::inverse_depth, gi) == Approx(0.5));
}

TEST_CASE("parametrization Jacobians match central differences", "[gpf][ekf][point_model]") {
  const Vec3 X(0.3, -0.2, 1.7);
  const Vec3 p = inverse_of_point(X);
  CHECK((point_of_inverse(p) - X).norm() < 1e-14);
  CHECK((J_X_p(p) - numeric<3>(point_of_inverse, p)).cwiseAbs().maxCoeff() < 1e-7);
  CHECK((J_p_X(X) - numeric<3>(inverse_of_point, X)).cwiseAbs().maxCoeff() < 1e-7);
  CHECK((J_X_p(p) * J_p_X(X) - Mat3::Identity()).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("motion and measurement Jacobians match central differences", "[gpf][ekf][point_model]") {
  Rng rng(7, 0);
  for (const char* regime : {"identity", "tiny", "random"}) {
    for (Param m : {Param::cartesian, Param::inverse_depth}) {
      INFO(regime << (m == Param::cartesian ? " cartesian" : " inverse_depth"));
      const SE3 T = motion(regime, rng);
      const Vec3 X(0.1 * rng.normal(), 0.1 * rng.normal(), 2.0 + 0.2 * rng.normal());
      const Vec3 state = m == Param::cartesian ? X : inverse_of_point(X);
      // The moved state is the same point seen from the new camera.
      CHECK((point(m, move(m, T, state)) - T.act(X)).norm() < 1e-12);
      const auto fm = [&](const Vec3& q) -> Vec3 { return move(m, T, q); };
      const double scale = J_move(m, T, state).cwiseAbs().maxCoeff();
      CHECK((J_move(m, T, state) - numeric<3>(fm, state)).cwiseAbs().maxCoeff() < 1e-7 * scale);
      const auto fh = [&](const Vec3& q) -> Vec2 { return measure(m, q); };
      CHECK((J_measure(m, state) - numeric<2>(fh, state)).cwiseAbs().maxCoeff() < 1e-7);
      CHECK((measure(m, state) - X.head<2>() / X.z()).norm() < 1e-14);
    }
  }
}

TEST_CASE("prediction rotates the covariance and adds Q", "[gpf][ekf][point_model]") {
  const SE3 T = SE3::exp((Twist() << 0.01, -0.02, 0.03, 0.1, -0.2, 0.05).finished());
  Gaussian3 g;
  g.mean = Vec3(0.1, 0.2, 1.5);
  g.cov << 0.01, 0.002, 0.001, 0.002, 0.02, 0.003, 0.001, 0.003, 0.05;
  Gaussian3 h = g;
  predict(Param::cartesian, T, 0.04, 0, 0, h);  // no process noise: exactly R cov R^T
  const Mat3& R = T.rotation();
  CHECK((h.cov - R * g.cov * R.transpose()).cwiseAbs().maxCoeff() < 1e-15);
  CHECK((h.mean - T.act(g.mean)).norm() < 1e-15);

  // Q is the covariance of dX = -dt (dv + dw x X): check its action on a direction by hand.
  const double dt = 0.04, sv = 0.01, sw = 0.02;
  const Mat3 Q = process_noise_point(g.mean, dt, sv, sw);
  const Vec3 u = g.mean.normalized();  // along X, the rotation noise adds nothing
  CHECK(u.dot(Q * u) == Approx(dt * dt * sv * sv));
  const Vec3 w = g.mean.cross(Vec3::UnitX()).normalized();  // across X: |X|^2 sw^2 more
  CHECK(w.dot(Q * w) == Approx(dt * dt * (sv * sv + sw * sw * g.mean.squaredNorm())));
}

TEST_CASE("make_spd symmetrizes, clamps and rejects non-finite input", "[gpf][ekf][point_model]") {
  Mat3 A;
  A << 1, 2, 0, 2, 1, 0, 0, 0, 1e-30;  // eigenvalues 3, -1, 1e-30
  make_spd(A, 1e-6, 10, 0, Mat3::Identity());
  CHECK(is_spd(A));
  Eigen::SelfAdjointEigenSolver<Mat3> es(A);
  CHECK(es.eigenvalues().minCoeff() == Approx(1e-6));
  CHECK(es.eigenvalues().maxCoeff() == Approx(3));

  Mat3 B = Mat3::Identity();
  B(0, 1) = std::nan("");
  make_spd(B, 1e-6, 10, 0, 2 * Mat3::Identity());
  CHECK(B == 2 * Mat3::Identity());
}

TEST_CASE("ziggurat normals have the moments and tails of N(0, 1)", "[gpf][point_model]") {
  const int n = 400000;
  for (const char* how : {"one at a time", "fill"}) {
    INFO(how);
    Rng rng(42, 3);
    std::vector<double> x(n);
    if (std::string(how) == "fill")
      ziggurat::fill_normal(rng, x.data(), n);
    else
      for (auto& v : x) v = ziggurat::normal(rng);
    double s1 = 0, s2 = 0, s4 = 0;
    int beyond2 = 0, beyond_r = 0;
    for (double v : x) {
      s1 += v, s2 += v * v, s4 += v * v * v * v;
      beyond2 += std::abs(v) > 2;
      beyond_r += std::abs(v) > ziggurat::kR;
    }
    CHECK(std::abs(s1 / n) < 5 * std::sqrt(1.0 / n));
    CHECK(s2 / n == Approx(1).margin(5 * std::sqrt(2.0 / n)));
    CHECK(s4 / n == Approx(3).margin(5 * std::sqrt(96.0 / n)));
    // P(|x| > 2) = erfc(2 / sqrt 2) = 0.0455; P(|x| > R) = erfc(R / sqrt 2) (the tail branch).
    const double p2 = std::erfc(2 / std::sqrt(2.0)), pr = std::erfc(ziggurat::kR / std::sqrt(2.0));
    CHECK(beyond2 == Approx(p2 * n).margin(5 * std::sqrt(p2 * n)));
    CHECK(beyond_r == Approx(pr * n).margin(5 * std::sqrt(pr * n)));
  }
  // The layers have equal areas and close at the top (x[256] = 0 is reached).
  const auto& t = ziggurat::tables();
  CHECK(std::exp(-0.5 * t.x[ziggurat::kLayers - 1] * t.x[ziggurat::kLayers - 1]) +
            ziggurat::kV / t.x[ziggurat::kLayers - 1] == Approx(1).margin(1e-8));
  // Same Rng state, same draws.
  Rng a(1, 2), b(1, 2);
  for (int j = 0; j < 1000; ++j) REQUIRE(ziggurat::normal(a) == ziggurat::normal(b));
}
