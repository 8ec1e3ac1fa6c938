// The `observer` estimator (De Luca et al. 2008; Spica & Robuffo Giordano
// 2013): its model against numerical differentiation of a moving point, the
// exact prediction for large motions, the error recursion against a
// hand-derived closed form (lateral translation makes it exactly linear), the
// continuous critically damped solution as dt -> 0, both projections, the
// clamp, the gain rule, a noise-free servo on the paper scene, determinism.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "filter_support.hpp"
#include "ibvs/estimation/observer.hpp"
#include "ibvs/sim/trial.hpp"
#include "support/cli.hpp"

using namespace ibvs;
using namespace ibvs::test;
namespace ob = ibvs::observer;

namespace {

constexpr ob::Projection kBoth[] = {ob::Projection::planar, ob::Projection::spherical};
const char* name(ob::Projection p) { return p == ob::Projection::planar ? "planar" : "spherical"; }

/// The point after the camera moved with twist v for tau (camera frame): exp(v tau)^-1 X.
Vec3 moved(const Vec3& X, const Twist& v, double tau) { return SE3::exp(v * tau).inverse().act(X); }

Twist twist(double vx, double vy, double vz, double wx, double wy, double wz) {
  Twist v;
  v << vx, vy, vz, wx, wy, wz;
  return v;
}

}  // namespace

TEST_CASE("observer model: xi' = f_m + Omega^T chi and chi' = f_u match a moving point", "[observer]") {
  // Central differences of (xi, chi) of X(tau) = exp(v tau)^-1 X at tau = 0.
  const Vec3 Xs[] = {{0.1, -0.2, 1.5}, {-0.4, 0.3, 0.8}, {0.0, 0.0, 2.0}};
  const Twist vs[] = {twist(0.1, -0.05, 0.2, 0.3, -0.2, 0.5), twist(-0.3, 0.2, -0.1, 0, 0, 0),
                      twist(0, 0, 0, 0.4, 0.1, -0.3)};
  for (ob::Projection p : kBoth)
    for (const Vec3& X : Xs)
      for (const Twist& v : vs) {
        INFO(name(p) << " X " << X.transpose() << " v " << v.transpose());
        const double d = 1e-6;
        const ob::State a = ob::state_of_point(p, moved(X, v, d)), b = ob::state_of_point(p, moved(X, v, -d));
        const Vec3 dxi = (a.xi - b.xi) / (2 * d);
        const double dchi = (a.chi - b.chi) / (2 * d);
        const ob::State e = ob::state_of_point(p, X);
        const Vec3 model = ob::f_m(p, e.xi, v) + ob::omega(p, e.xi, v) * e.chi;
        CHECK((model - dxi).norm() < 1e-8);
        CHECK(std::abs(ob::f_u(p, e.xi, e.chi, v) - dchi) < 1e-8);
        // Omega^T is the regressor of chi: the part of xi' linear in chi (v scaled, w kept).
        const Vec3 Om = ob::omega(p, e.xi, v);
        const double dc = 1e-6;
        const Vec3 num = (ob::f_m(p, e.xi, v) + Om * (e.chi + dc) - (ob::f_m(p, e.xi, v) + Om * (e.chi - dc))) / (2 * dc);
        CHECK((num - Om).norm() < 1e-9);
        // Excitation: |Omega|^2; for the sphere |v|^2 - (xi . v)^2 (the part of v across the ray).
        if (p == ob::Projection::spherical) {
          const Vec3 lin = v.head<3>();
          CHECK(ob::excitation(p, e.xi, v) == Approx(lin.squaredNorm() - std::pow(e.xi.dot(lin), 2)).margin(1e-15));
        }
      }
}

TEST_CASE("observer prediction is exact for large motions, a held-measurement Euler step is not", "[observer]") {
  // A correct estimate moved through 40 deg and 0.3 m stays correct; chi Euler-integrated with
  // xi held (the continuous observer at the frame rate) drifts.
  const Vec3 X(0.2, -0.1, 1.2);
  const Twist v = twist(0.3, -0.2, 0.4, 0.4, -0.3, 0.5);  // |w| = 0.71 rad/s
  const double dt = 1.0;
  const SE3 T = SE3::exp(v * dt).inverse();
  for (ob::Projection p : kBoth) {
    INFO(name(p));
    ob::State e = ob::state_of_point(p, X);
    REQUIRE(ob::predict(p, T, e));
    const ob::State truth = ob::state_of_point(p, T.act(X));
    CHECK((e.xi - truth.xi).norm() < 1e-14);
    CHECK(std::abs(e.chi - truth.chi) < 1e-14);
    // The full step with the exact measurement keeps it exact (zero innovation).
    ob::State f = ob::state_of_point(p, X);
    ob::step(p, ob::Gains{}, T, v, dt, truth.xi, 0.01, 100, f);
    CHECK((f.xi - truth.xi).norm() < 1e-14);
    CHECK(std::abs(f.chi - truth.chi) < 1e-14);
    const ob::State s0 = ob::state_of_point(p, X);
    const double euler = s0.chi + dt * ob::f_u(p, truth.xi, s0.chi, v);
    CHECK(std::abs(euler - truth.chi) > 0.05 * truth.chi);
  }
}

TEST_CASE("observer error recursion under lateral translation matches the hand-derived linear map", "[observer]") {
  // Planar, v = (vx, vy, 0), w = 0: Omega^T = -(vx, vy, 0) = const, Z = const and f_u = 0, so with
  // a = u . xi_tilde, b = chi - chi_hat, sigma = |v|, c the gain along u, E = exp(-c dt),
  // phi = (1 - E)/c the frame maps (a, b) exactly by
  //   predict:  a <- a + sigma dt b           (the estimated point moves by chi_hat t, t = -v dt)
  //   correct:  a <- E a,  b <- b - alpha sigma phi a
  // i.e. M = [E, E sigma dt; -alpha sigma phi, 1 - alpha sigma^2 phi dt].
  const Vec3 X(0.05, -0.02, 1.5);
  const Vec3 step(0.004, -0.002, 0);
  const double dt = 0.04, sigma = step.norm() / dt;
  for (const char* rule : {"critical", "fixed"}) {
    for (double alpha : {300.0, 3000.0}) {
      INFO(rule << " alpha " << alpha);
      auto est = make({{"type", "observer"}, {"prior_depth", 1.0}, {"alpha", alpha}, {"gain_rule", rule}, {"h", 2.0}});
      Rng rng(1, 0);
      const int frames = 150;
      const Run r = translate(*est, X, step, frames, rng);
      const double c = std::string(rule) == "critical" ? std::max(2 * std::sqrt(alpha) * sigma, 2.0) : 2.0;
      const double E = std::exp(-c * dt), phi = (1 - E) / c;
      Eigen::Matrix2d M;
      M << E, E * sigma * dt, -alpha * sigma * phi, 1 - alpha * sigma * sigma * phi * dt;
      Eigen::Vector2d ab(0, 1 / X.z() - 1 / 1.0);
      for (int k = 0; k < frames; ++k) {
        INFO("frame " << k);
        CHECK(r.z[k] == Approx(X.z()));
        CHECK(1 / r.z[k] - 1 / r.zhat[k] == Approx(ab[1]).margin(1e-12));
        ab = M * ab;
      }
      // And it converged: the largest |eigenvalue| of M < 1 gives the rate.
      CHECK(std::abs(r.zhat.back() - X.z()) < 0.01 * X.z());
    }
  }
}

TEST_CASE("observer with small dt follows the continuous critically damped solution", "[observer]") {
  // Continuous, linear (lateral translation): a' = -c a + sigma b, b' = -alpha sigma a; with
  // c = 2 sqrt(alpha) sigma the double root is -r, r = sqrt(alpha) sigma, and from a(0) = 0:
  //   b(t) = b0 (1 + r t) exp(-r t).
  const double alpha = 1000, dt = 1e-3, Z = 1.5, Z0 = 1.0;
  const Twist v = twist(0.1, 0.05, 0, 0, 0, 0);
  const double sigma = v.head<3>().norm(), r = std::sqrt(alpha) * sigma;
  const ob::Gains g{alpha, true, 0.1};
  REQUIRE(ob::parallel_gain(g, sigma) == Approx(2 * r));
  const SE3 T = SE3::exp(v * dt).inverse();
  Vec3 X(0.05, -0.02, Z);
  ob::State e{ob::feature(ob::Projection::planar, X.head<2>() / X.z()), 1 / Z0};
  const double b0 = 1 / Z - 1 / Z0;
  double worst = 0;
  for (int k = 1; k <= 3000; ++k) {  // 3 s: r t = 3.4
    X = T.act(X);
    ob::step(ob::Projection::planar, g, T, v, dt, ob::feature(ob::Projection::planar, X.head<2>() / X.z()), 0.01,
             100, e);
    const double t = k * dt;
    const double b = 1 / Z - e.chi, b_ref = b0 * (1 + r * t) * std::exp(-r * t);
    worst = std::max(worst, std::abs(b - b_ref));
  }
  // First order in dt: the split costs O(r dt) of b0 (r dt = 1.1e-3).
  CHECK(worst < 3 * r * dt * std::abs(b0));
}

TEST_CASE("observer critical gain: double real pole at -sqrt(alpha) sigma, H = c I", "[observer]") {
  for (double alpha : {10.0, 1000.0})
    for (double sigma : {0.05, 0.3}) {
      INFO("alpha " << alpha << " sigma " << sigma);
      const ob::Gains g{alpha, true, 1e-3};
      const double c = ob::parallel_gain(g, sigma);
      // The linear error dynamics along u: [a; b]' = [-c, sigma; -alpha sigma, 0] [a; b].
      Eigen::Matrix2d A;
      A << -c, sigma, -alpha * sigma, 0;
      const double tr = A.trace(), det = A.determinant();
      CHECK(tr * tr - 4 * det == Approx(0).margin(1e-9 * tr * tr));  // discriminant 0: critical
      CHECK(-tr / 2 == Approx(std::sqrt(alpha) * sigma));
      // The floor h applies only below the excitation where it takes over.
      CHECK(ob::parallel_gain(ob::Gains{alpha, true, 10 * c}, sigma) == Approx(10 * c));
      CHECK(ob::parallel_gain(ob::Gains{alpha, false, 0.7}, sigma) == 0.7);
    }
  // The H the correction applies: feed a unit innovation along and across Omega^T and read exp(-H dt).
  const ob::Gains g{500, true, 2.0};
  const Vec3 Om(0.1, -0.2, 0);
  const double dt = 0.04, c = ob::parallel_gain(g, Om.norm());
  const Vec3 u = Om.normalized(), w(-u.y(), u.x(), 0);
  Mat3 E;
  for (int j = 0; j < 3; ++j) {
    ob::State e{Vec3::Zero(), 1.0};
    const Vec3 xi = Vec3::Unit(j);
    ob::correct(ob::Projection::planar, g, xi, Om, dt, e);
    E.col(j) = xi - e.xi;  // = exp(-H dt) xi
  }
  CHECK((E - E.transpose()).norm() < 1e-15);
  CHECK(u.dot(E * u) == Approx(std::exp(-c * dt)));
  CHECK(w.dot(E * w) == Approx(std::exp(-c * dt)));  // H = c I: across Omega^T too
  CHECK(std::abs(u.dot(E * w)) < 1e-15);
}

TEST_CASE("observer spherical converges where planar does, and hands Z to the controller", "[observer]") {
  // Off-axis point, a translation with a component along the ray and a rotation.
  const Twist v = twist(0.1, -0.05, 0.03, 0.05, 0.02, -0.1);
  const double dt = 0.04;
  const SE3 T = SE3::exp(v * dt).inverse();
  for (ob::Projection p : kBoth) {
    INFO(name(p));
    Vec3 X(0.3, -0.2, 1.4);
    ob::State e{ob::feature(p, X.head<2>() / X.z()), 0};
    e.chi = e.xi.z() / 0.8;  // prior depth 0.8 m
    CHECK(ob::depth(e) == Approx(0.8));
    for (int k = 0; k < 150; ++k) {
      X = T.act(X);
      ob::step(p, ob::Gains{2000, true, 1}, T, v, dt, ob::feature(p, X.head<2>() / X.z()), 0.01, 100, e);
    }
    REQUIRE(X.z() > 0.5);
    CHECK(std::abs(ob::depth(e) - X.z()) < 1e-8 * X.z());
    if (p == ob::Projection::spherical) CHECK(e.xi.norm() == Approx(1).epsilon(1e-14));
  }
}

TEST_CASE("observer clamps the estimate to [min_depth, max_depth]", "[observer]") {
  for (ob::Projection p : kBoth) {
    INFO(name(p));
    ob::State e{ob::feature(p, Vec2(0.3, 0.1)), 0};
    e.chi = e.xi.z() / 0.001;
    ob::clamp(e, 0.2, 5);
    CHECK(ob::depth(e) == Approx(0.2));
    e.chi = e.xi.z() / 1e4;
    ob::clamp(e, 0.2, 5);
    CHECK(ob::depth(e) == Approx(5));
    // A huge innovation cannot push it out.
    const Twist v = twist(0.5, 0, 0, 0, 0, 0);
    const SE3 T = SE3::exp(v * 0.04).inverse();
    for (double off : {0.3, -0.3}) {
      ob::State f{ob::feature(p, Vec2(0, 0)), 0};
      f.chi = f.xi.z() / 1.0;
      ob::step(p, ob::Gains{1e6, true, 1}, T, v, 0.04, ob::feature(p, Vec2(off, 0)), 0.2, 5, f);
      const double Z = ob::depth(f);
      CHECK(Z >= 0.2 * (1 - 1e-12));
      CHECK(Z <= 5 * (1 + 1e-12));
      CHECK((Z == Approx(0.2) || Z == Approx(5)));
    }
  }
  // Through the estimator: a prior outside the interval starts on its edge.
  auto est = make({{"type", "observer"}, {"prior_depth", 50.0}, {"max_depth", 3.0}});
  Rng rng(1, 0);
  const Run r = translate(*est, Vec3(0, 0, 1.5), Vec3(0, 0, 0), 2, rng);
  CHECK(r.zhat[0] == Approx(3.0));
}

TEST_CASE("observer servo on the paper scene, noise-free: depth error < 1%", "[observer]") {
  for (const char* proj : {"planar", "spherical"}) {
    INFO(proj);
    const std::vector<std::string> sets = {"noise.pixel_sigma=0", std::string("estimator.projection=") + proj,
                                           "control.max_iterations=150"};
    const Config c = config::load(source_path("configs/paper/observer.json"), sets);
    Workspace ws(c);
    const TrialSetup setup = TrialSetup::nominal(c);
    Trial t(c, ws, setup);
    std::vector<double> err;
    while (t.step() == Status::running) err.push_back(t.last_row().depth_error_pct.first);
    err.push_back(t.last_row().depth_error_pct.first);
    CHECK(t.status() == Status::max_iterations);
    CHECK(err.front() > 10);  // the prior 1.3 m against 1.56-1.67 m
    CHECK(err[100] < 1.0);
    CHECK(err.back() < 1.0);
    // zstd: none; excitation: |Omega|^2 >= 0, zero at k = 0.
    CHECK(std::isnan(ws.zstd[0]));
    CHECK(ws.extras.rows() == 1);
    CHECK((ws.extras.array() >= 0).all());
  }
}

TEST_CASE("observer is deterministic and draws nothing", "[observer]") {
  auto a = make({{"type", "observer"}, {"prior_depth", 1.1}});
  auto b = make({{"type", "observer"}, {"prior_depth", 1.1}});
  Rng ra(1, 0), rb(2, 7);
  const Run x = translate(*a, Vec3(0.1, 0.05, 1.5), Vec3(0.003, 0.001, 0.001), 40, ra, 1e-3);
  const Run y = translate(*b, Vec3(0.1, 0.05, 1.5), Vec3(0.003, 0.001, 0.001), 40, rb, 1e-3);
  CHECK(x.zhat == y.zhat);
  Rng fresh(1, 0);
  CHECK(ra.bits() == fresh.bits());  // nothing was drawn
  // reset() starts over: the same run again gives the same numbers.
  const Run z = translate(*a, Vec3(0.1, 0.05, 1.5), Vec3(0.003, 0.001, 0.001), 40, ra, 1e-3);
  CHECK(z.zhat == x.zhat);
}

TEST_CASE("observer parameter errors name their key path", "[observer]") {
  using V = std::vector<std::string>;
  CHECK(error_paths({{"type", "observer"}, {"prior_depth", 0}}) == V{"/estimator/prior_depth"});
  CHECK(error_paths({{"type", "observer"}, {"alpha", -1}}) == V{"/estimator/alpha"});
  CHECK(error_paths({{"type", "observer"}, {"projection", "fisheye"}}) == V{"/estimator/projection"});
  CHECK(error_paths({{"type", "observer"}, {"min_depth", 2}, {"max_depth", 1}}) == V{"/estimator/max_depth"});
  CHECK(error_paths({{"type", "observer"}, {"prior_depth_sigma", 0.3}}) == V{"/estimator/prior_depth_sigma"});
  CHECK(error_paths({{"type", "observer"}, {"projection", "spherical"}, {"gain_rule", "fixed"}, {"h", 3}}).empty());
}

TEST_CASE("observer: the estimates at its depth clamp are counted, row by row and point by point", "[observer]") {
  // With the default prior (1 m) on an object 3.5 m away, the estimates of this
  // scene fall to 0.26-0.88 m on the way: min_depth 0.9 m clamps them.
  const auto j = nlohmann::json::parse(R"({
    "camera": {"fx": 800, "fy": 800, "cx": 320, "cy": 240, "width": 640, "height": 480},
    "points": [[-0.3, -0.3, 0], [0.3, -0.3, 0], [0.3, 0.3, 0], [-0.3, 0.3, 0]],
    "initial_pose": {"translation": [0.1, -0.05, 3.5], "thetau_deg": [5, -5, 10]},
    "desired_pose": {"translation": [0, 0, 1.5], "thetau_deg": [0, 0, 0]},
    "control": {"gain": 0.5, "max_iterations": 300},
    "estimator": {"type": "observer"}
  })");
  for (const double min_depth : {0.9, 0.01}) {
    auto jj = j;
    jj["estimator"]["min_depth"] = min_depth;
    const Config c = config::parse(jj, "test.json");
    struct AtClamp final : TraceSink {
      double bound = 0;
      long long count = 0;
      void row(const Trial& t) override {
        for (Eigen::Index i = 0; i < t.workspace().n; ++i)
          count += std::abs(t.workspace().zhat[i] - bound) <= 1e-12 * bound;  // at the bound, to rounding
      }
    } sink;
    sink.bound = min_depth;
    Workspace ws(c);
    const TrialSetup setup = TrialSetup::nominal(c);
    run_trial(c, ws, setup, &sink);
    INFO("min_depth " << min_depth);
    CHECK(ws.estimator->clamped_estimates() == sink.count);
    if (min_depth == 0.9) CHECK(sink.count > 10);
    else CHECK(sink.count == 0);
  }
}
