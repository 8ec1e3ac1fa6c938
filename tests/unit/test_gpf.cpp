// The `gpf` estimator: parallax recovers a known depth, a covariance that stays usable over long
// runs, thread-count invariance, and config errors with their key paths.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/LU>
#include <nlohmann/json.hpp>
#include <omp.h>

#include "ibvs/scenario/config.hpp"
#include "ibvs/estimation/point_model.hpp"
#include "ibvs/sim/trial.hpp"
#include "filter_support.hpp"

using namespace ibvs;
using namespace ibvs::test;

namespace {

struct ZhatSink : TraceSink {
  std::vector<double> values;
  void row(const Trial& t) override {
    for (Eigen::Index i = 0; i < t.workspace().n; ++i) {
      values.push_back(t.workspace().zhat[i]);
      const double ess = t.workspace().extras(0, i);
      values.push_back(std::isnan(ess) ? -1.0 : ess);  // NaN (no update yet) would never compare equal
    }
  }
};

/// Corke's RVC 4-point scene (share/reference/mvtb/rvc3.json, copied): every point starts 6 m deep,
/// against the default prior 1 +- 0.3 m; gain 2 makes the first motion large.
json rvc_config(const json& estimator) {
  json j = json::parse(R"({
    "camera": {"fx": 800, "fy": 800, "cx": 500, "cy": 500, "width": 1000, "height": 1000},
    "points": [[-0.25, -0.25, 0], [-0.25, 0.25, 0], [0.25, 0.25, 0], [0.25, -0.25, 0]],
    "initial_pose": {"translation": [-1.3899780883047137, -0.26069314151464296, 6.0],
                     "quaternion": [0.955336489125606, 0.0, 0.0, -0.2955202066613396]},
    "desired_pose": {"translation": [0, 0, 1.0], "thetau_deg": [0, 0, 0]},
    "control": {"gain": 2.0, "dt": 0.04, "max_iterations": 300, "tolerance": 0.000625},
    "noise": {"pixel_sigma": 0}, "seed": 1})");
  j["estimator"] = estimator;
  return j;
}

/// One prior frame, then one update after the camera moved by cMc (previous frame in the current one).
struct OneStep {
  double zhat, zstd, ess, stages;
};
OneStep one_step(DepthEstimator& est, const Vec3& X0, const SE3& cMc, Rng& rng) {
  VecX s(2), zt(1), zs(1), zhat(1), zstd(1);
  zt.setConstant(std::numeric_limits<double>::quiet_NaN());
  zs.setConstant(1.0);
  const Twist v = Twist::Zero();
  const SE3 I = SE3::identity();
  est.reset();
  s = X0.head<2>() / X0.z();
  est.estimate(Frame{0, s, zt, zs, I, v}, rng, zhat, zstd);
  const Vec3 X1 = cMc.act(X0);
  s = X1.head<2>() / X1.z();
  est.estimate(Frame{1, s, zt, zs, cMc, v}, rng, zhat, zstd);
  MatX extra(2, 1);
  est.extra_values(extra);
  return {zhat[0], zstd[0], extra(0, 0), extra(1, 0)};
}

}  // namespace

TEST_CASE("gpf progressive update is the exact Bayesian update in the linear-Gaussian limit", "[gpf]") {
  // Inverse depth: the state's (x, y) is the feature, so the likelihood N(s; (x, y), R) is Gaussian in the
  // state and the posterior of the moved Gaussian belief is the Kalman one, computed here in closed form.
  // A point 6 m deep, prior 1 +- 0.3 m, a 0.3 m sideways step: the predicted feature spreads over ~0.09
  // (72 px), 360 likelihood widths of 0.2 px; one plain update keeps about one sample.
  using namespace point_model;
  const double px = 0.2, f = 1000;
  const Vec3 X0(0.3, -0.2, 6.0);
  const SE3 cMc(Mat3::Identity(), Vec3(-0.3, 0.05, 0));
  const Vec2 s0 = X0.head<2>() / X0.z();
  Mat2 R = Mat2::Identity() * std::pow(px / f, 2);
  Gaussian3 g = init(Param::inverse_depth, s0, R, 1.0, 0.3);
  predict(Param::inverse_depth, cMc, 0.04, 0, 0, g);
  const Vec3 X1 = cMc.act(X0);
  const Vec2 nu = X1.head<2>() / X1.z() - g.mean.head<2>();
  const Mat2 S = g.cov.topLeftCorner<2, 2>() + R;
  const Eigen::Matrix<double, 3, 2> K = g.cov.leftCols<2>() * S.inverse();
  const Vec3 mean = g.mean + K * nu;
  const Mat3 P = g.cov - K * g.cov.topRows<2>();
  const double z_kf = 1 / mean.z(), s_kf = std::sqrt(P(2, 2)) / (mean.z() * mean.z());
  REQUIRE(std::sqrt(S(0, 0)) * f / px > 100);  // the case the issue describes

  const json base = {{"type", "gpf"}, {"particles", 4000}, {"prior_depth", 1.0}, {"prior_depth_sigma", 0.3},
                     {"process_noise", {0, 0}}, {"pixel_sigma", px}};
  json prog = base;
  prog["max_stages"] = 100;
  auto est = make(prog);
  Rng rng(5, 0);
  const OneStep r = one_step(*est, X0, cMc, rng);
  INFO("kalman " << z_kf << " +- " << s_kf << ", gpf " << r.zhat << " +- " << r.zstd << ", stages " << r.stages);
  CHECK(r.stages > 3);                          // the likelihood was split
  CHECK(r.stages < 100);                        // and the exponents added up to 1 before the cap
  CHECK(r.ess >= 0.5 * 4000);                   // the last stage kept the target ESS
  CHECK(std::abs(r.zhat - z_kf) < 0.1 * s_kf);  // the Kalman mean, up to Monte Carlo noise
  CHECK(r.zstd == Approx(s_kf).epsilon(0.15));  // and its spread

  // The plain (paper) update collapses on the same step: far from the posterior, the ESS near 1.
  json plain = base;
  plain["update"] = "plain";
  auto est_plain = make(plain);
  Rng rng2(5, 0);
  const OneStep q = one_step(*est_plain, X0, cMc, rng2);
  CHECK(q.stages == 1);
  CHECK(q.ess < 5);
  CHECK(std::abs(q.zhat - z_kf) > std::abs(r.zhat - z_kf));
}

TEST_CASE("gpf progressive update keeps the target ESS on a large first motion", "[gpf]") {
  // The RVC scene with the default keys (prior 1 +- 0.3 m, points 6 m deep): the first update of every point.
  for (double target : {0.3, 0.5, 0.8}) {
    INFO("target_ess " << target);
    const Config c = config::parse(rvc_config({{"type", "gpf"}, {"target_ess", target}}), "test.json");
    Workspace ws(c);
    const TrialSetup setup = TrialSetup::nominal(c);
    Trial t(c, ws, setup);
    t.step();
    t.step();  // the first update
    for (Eigen::Index i = 0; i < ws.n; ++i) {
      CHECK(ws.extras(0, i) >= target * 200);
      CHECK(ws.extras(1, i) > 1);  // it took stages: one plain update would not keep the ESS
    }
  }
  const Config c = config::parse(rvc_config({{"type", "gpf"}, {"update", "plain"}}), "test.json");
  Workspace ws(c);
  const TrialSetup setup = TrialSetup::nominal(c);
  Trial t(c, ws, setup);
  t.step();
  t.step();
  for (Eigen::Index i = 0; i < ws.n; ++i) CHECK(ws.extras(0, i) < 0.05 * 200);  // the issue: ESS about 1
}

TEST_CASE("gpf with default keys converges on the RVC scene from a prior 6 times off", "[gpf]") {
  for (int seed : {1, 2, 3}) {
    INFO("seed " << seed);
    json cfg = rvc_config({{"type", "gpf"}, {"particles", 100}});
    cfg["seed"] = seed;
    const Config c = config::parse(cfg, "test.json");
    Workspace ws(c);
    const TrialResult r = run_trial(c, ws, TrialSetup::nominal(c));
    CHECK(r.status == Status::converged);
    CHECK(r.depth_error_pct_mean < 1.0);
  }
}

TEST_CASE("process noise follows the simulation's velocity noise, floored when asked, unless process_noise is given", "[gpf][ekf]") {
  // Same draws, same frames: an estimator built with a setup velocity noise must give exactly the numbers of
  // one given that noise as process_noise (and, below the floor, of one given the floor).
  const auto deg = [](double a) { return a * std::numbers::pi / 180.0; };  // as the config reader converts
  const auto run = [](const json& e, double sv, double sw_rad) {
    const Config c = config::parse(base_config(e), "test.json");
    auto est = c.make_estimator(EstimatorSetup{c.camera, 1, 0.5, 0.04, sv, sw_rad});
    Rng rng(3, 0);
    return translate(*est, Vec3(0.05, 0.02, 1.4), Vec3(0.003, -0.001, 0.002), 30, rng, 0.5e-3);
  };
  for (const char* type : {"gpf", "ekf"}) {
    INFO(type);
    json e = {{"type", type}};
    if (e["type"] == "gpf") e["particles"] = 50;
    const auto with = [&](const json& extra) {
      json x = e;
      x.update(extra);
      return x;
    };
    // Above the floor: the simulation's noise.
    const Run a = run(e, 0.01, deg(0.5));
    const Run b = run(with({{"process_noise", {0.01, 0.5}}}), 0, 0);
    CHECK(a.zhat == b.zhat);
    CHECK(a.zstd == b.zstd);
    // No floor by default: the simulation's noise, also when it is zero or tiny.
    const Run c0 = run(e, 0, 0);
    const Run d0 = run(with({{"process_noise", {0, 0}}}), 0.01, deg(0.5));
    CHECK(c0.zstd == d0.zstd);
    const Run c1 = run(e, 1e-5, deg(1e-3));
    const Run d1 = run(with({{"process_noise", {1e-5, 1e-3}}}), 0, 0);
    CHECK(c1.zstd == d1.zstd);
    // Below a given floor: the floor.
    const Run f = run(with({{"min_process_noise", {0.0005, 0.025}}}), 1e-5, deg(1e-3));
    const Run d = run(with({{"process_noise", {0.0005, 0.025}}}), 0, 0);
    CHECK(f.zstd == d.zstd);
    CHECK_FALSE(f.zstd == c1.zstd);
    const Run c2 = run(with({{"min_process_noise", {0.004, 0.3}}}), 0.003, deg(0.2));
    const Run d2 = run(with({{"process_noise", {0.004, 0.3}}}), 0, 0);
    CHECK(c2.zstd == d2.zstd);
    // Per component: translation from the simulation, rotation from the floor.
    const Run m = run(with({{"min_process_noise", {0.0005, 0.025}}}), 0.01, 0);
    const Run m2 = run(with({{"process_noise", {0.01, 0.025}}}), 0, 0);
    CHECK(m.zstd == m2.zstd);
    // Given explicitly, process_noise wins over the simulation's.
    const Run p = run(with({{"process_noise", {0.0005, 0.01}}}), 0.05, deg(2));
    const Run p2 = run(with({{"process_noise", {0.0005, 0.01}}}), 0, 0);
    CHECK(p.zstd == p2.zstd);
    CHECK(a.zstd != d.zstd);  // the rule changes something
  }
}

TEST_CASE("gpf recovers a known depth from pure-translation parallax", "[gpf]") {
  for (const char* param : {"inverse_depth", "cartesian"}) {
    INFO(param);
    auto est = make({{"type", "gpf"}, {"particles", 300}, {"parametrization", param}, {"prior_depth", 1.0},
                     {"prior_depth_sigma", 0.4}, {"process_noise", {0.0005, 0.0}}});
    Rng rng(11, 0);
    // A point 1.5 m ahead; the camera slides 4 mm sideways per frame (16 cm in 40 frames).
    const Run r = translate(*est, Vec3(0.05, -0.02, 1.5), Vec3(0.004, 0, 0), 40, rng, 0.5e-3);
    CHECK(r.zhat[0] == Approx(1.0));  // the prior, until parallax comes
    CHECK(std::abs(r.zhat.back() - r.z.back()) / r.z.back() < 0.01);
    CHECK(r.zstd.back() < 0.1 * r.zstd.front());
  }
}

TEST_CASE("gpf keeps its covariance positive definite over long runs", "[gpf]") {
  // No motion (no information on depth) and no process noise (the lock-up case),
  // then process noise with no information: both must stay finite and positive.
  for (const json& extra : {json{{"process_noise", {0, 0}}, {"estimate", "mean"}},
                            json{{"process_noise", {0.01, 1.0}}, {"estimate", "argmax"}, {"parametrization", "cartesian"}},
                            json{{"control_depth", "sample"}, {"likelihood", "robust"}}}) {
    INFO(extra.dump());
    json e = {{"type", "gpf"}, {"particles", 20}};
    e.update(extra);
    auto est = make(e);
    Rng rng(2, 0);
    const Run r = translate(*est, Vec3(0.05, 0.02, 1.2), Vec3(0, 0, 0), 3000, rng, 1e-3);
    for (std::size_t k = 0; k < r.zhat.size(); ++k) {
      if (!(std::isfinite(r.zstd[k]) && r.zstd[k] > 0 && std::isfinite(r.zhat[k]) && r.zhat[k] > 0))
        FAIL("frame " << k << ": zhat " << r.zhat[k] << ", zstd " << r.zstd[k]);
    }
  }
}

TEST_CASE("gpf output does not depend on the thread count", "[gpf]") {
  json cfg = base_config({{"type", "gpf"}, {"particles", 50}, {"prior_depth", 1.3}, {"prior_depth_sigma", 0.4}});
  cfg["noise"]["outlier_probability"] = 0.02;
  cfg["noise"]["velocity_sigma"] = {0.001, 0.1};
  const Config c = config::parse(cfg, "test.json");
  const TrialSetup setup = TrialSetup::nominal(c, 4);
  std::vector<std::vector<double>> by_threads;
  for (int threads : {1, 2}) {
    std::vector<std::vector<double>> out(static_cast<std::size_t>(threads));
#pragma omp parallel num_threads(threads)
    {
      Workspace ws(c);
      ZhatSink sink;
      run_trial(c, ws, setup, &sink);
      out[static_cast<std::size_t>(omp_get_thread_num())] = sink.values;
    }
    for (const auto& o : out) REQUIRE(o == out[0]);
    by_threads.push_back(out[0]);
  }
  REQUIRE(by_threads[0].size() > 40);
  CHECK(by_threads[0] == by_threads[1]);
}

TEST_CASE("gpf parameter errors name their key path", "[gpf]") {
  using V = std::vector<std::string>;
  CHECK(error_paths({{"type", "gpf"}, {"particles", 0}}) == V{"/estimator/particles"});
  CHECK(error_paths({{"type", "gpf"}, {"particles", 2.5}}) == V{"/estimator/particles"});
  CHECK(error_paths({{"type", "gpf"}, {"prior_depth", 0}}) == V{"/estimator/prior_depth"});
  CHECK(error_paths({{"type", "gpf"}, {"prior_depth", -1}}) == V{"/estimator/prior_depth"});
  CHECK(error_paths({{"type", "gpf"}, {"prior_depth_sigma", -0.1}}) == V{"/estimator/prior_depth_sigma"});
  CHECK(error_paths({{"type", "gpf"}, {"pixel_sigma", -1}}) == V{"/estimator/pixel_sigma"});
  CHECK(error_paths({{"type", "gpf"}, {"process_noise", {-0.1, 0}}}) == V{"/estimator/process_noise"});
  CHECK(error_paths({{"type", "gpf"}, {"process_noise", {0.1}}}) == V{"/estimator/process_noise"});
  CHECK(error_paths({{"type", "gpf"}, {"prior_depth_range", {2, 1}}}) == V{"/estimator/prior_depth_range"});
  CHECK(error_paths({{"type", "gpf"}, {"prior_depth_range", {1, 2}}, {"prior_depth", 1}}) ==
        V{"/estimator/prior_depth_range"});
  CHECK(error_paths({{"type", "gpf"}, {"estimate", "argmin"}}) == V{"/estimator/estimate"});
  CHECK(error_paths({{"type", "gpf"}, {"outlier_probability", 1}}) == V{"/estimator/outlier_probability"});
  CHECK(error_paths({{"type", "gpf"}, {"particls", 10}}) == V{"/estimator/particls"});
  CHECK(error_paths({{"type", "gpf"}, {"update", "staged"}}) == V{"/estimator/update"});
  CHECK(error_paths({{"type", "gpf"}, {"target_ess", 0}}) == V{"/estimator/target_ess"});
  CHECK(error_paths({{"type", "gpf"}, {"target_ess", 1}}) == V{"/estimator/target_ess"});
  CHECK(error_paths({{"type", "gpf"}, {"max_stages", 0}}) == V{"/estimator/max_stages"});
  CHECK(error_paths({{"type", "gpf"}, {"min_process_noise", {0.1, -1}}}) == V{"/estimator/min_process_noise"});
  // Several problems are all reported.
  CHECK(error_paths({{"type", "gpf"}, {"particles", -3}, {"prior_depth_sigma", -1}}).size() == 2);
  CHECK(error_paths({{"type", "gpf"}, {"prior_depth_range", {0.5, 3}}, {"particles", 10}}).empty());
}

TEST_CASE("gpf sequential init starts point k at iteration k from point 0", "[gpf]") {
  const Config c = config::parse(base_config({{"type", "gpf"}, {"particles", 50}, {"init", "sequential"},
                                              {"prior_depth", 1.0}, {"prior_depth_sigma", 0.3}}),
                                 "test.json");
  Workspace ws(c);
  const TrialSetup setup = TrialSetup::nominal(c);
  Trial t(c, ws, setup);
  for (int k = 0; k < 4; ++k) {
    t.step();
    // Point 0 filters from the start; points > k still ride on point 0's depth and get no update (ESS NaN).
    for (Eigen::Index i = k + 1; i < 4; ++i) {
      CHECK(ws.zhat[i] == Approx(ws.zhat[0]));
      CHECK(std::isnan(ws.extras(0, i)));
    }
    if (k > 0) CHECK(std::isfinite(ws.extras(0, 0)));
  }
}

TEST_CASE("gpf matched draws: the reported sigma counts the Monte Carlo error of the update", "[gpf][consistency]") {
  // One update with the camera still: the measurement informs (x, y) only, so the exact posterior of
  // rho = 1/Z is its prior N(rho0, s^2). Over many independent draws of the particles:
  //  - the estimate's spread is the Monte Carlo error of the weighted mean, (1/ESS - 1/M) s^2 for
  //    matched draws (regression on the matched normals removes the linear part of the weights), 1/ESS s^2
  //    for iid draws;
  //  - with a truth rho* ~ N(rho0, s^2), E[(rho_hat - rho*)^2 / s_hat^2] = E[(s^2 + (rho_hat - rho0)^2) / s_hat^2]
  //    is the one-step NEES: 1 for a consistent sigma. Without counting the error it would be about
  //    1 + 4 (1/ESS - 1/M) (the mean's error, the same again lost by the covariance about that mean,
  //    and the Jensen bias 2 (1/ESS - 1/M) of a noisy s_hat^2), 1.008 here.
  const double Z0 = 1.3, sZ = 0.4, rho0 = 1 / Z0, s_rho = sZ / (Z0 * Z0);
  const int seeds = 20000;
  for (const char* sampling : {"matched", "iid"}) {
    INFO(sampling);
    const bool matched = std::string(sampling) == "matched";
    const json e = {{"type", "gpf"}, {"sampling", sampling}, {"particles", 200}, {"prior_depth", Z0},
                    {"prior_depth_sigma", sZ}};
    auto est = make(e);  // assumed 0.5 px: the prior (x, y) spread equals the likelihood width, ESS ~ 0.7 M
    double sq = 0, nees = 0, excess = 0, ess_sum = 0;
    for (int k = 0; k < seeds; ++k) {
      Rng rng(1000 + std::uint64_t(k), 0);
      const OneStep r = one_step(*est, Vec3(0.05, -0.02, 1.6), SE3::identity(), rng);
      REQUIRE(r.stages == 1);  // ESS above the target: one stage, the formulas' case
      const double rho = 1 / r.zhat, s_hat = r.zstd / (r.zhat * r.zhat);  // first order, as zstd is
      const double d = rho - rho0;
      sq += d * d;
      nees += (s_rho * s_rho + d * d) / (s_hat * s_hat);
      excess += 1 / r.ess - 1.0 / 200;
      ess_sum += r.ess;
    }
    const double var = sq / seeds / (s_rho * s_rho), mc = excess / seeds, ess = ess_sum / seeds;
    CHECK(ess > 100);
    CHECK(ess < 180);
    if (matched) {
      CHECK(var == Approx(mc).epsilon(0.2));
      CHECK(nees / seeds == Approx(1).margin(0.003));  // 1.0015 measured; 1.008 if the error were not counted
    } else {
      CHECK(var == Approx(1 / ess).epsilon(0.2));
      CHECK(nees / seeds > 1 + 1 / ess);  // the paper's eq. 12 is overconfident by more than its mean's error
    }
  }
}
