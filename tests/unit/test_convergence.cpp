// With true depths the error decays as the control law predicts. Two cases
// where the expectation can be derived exactly:
//  - a pure approach along the optical axis (4 points, e in range(L)): the
//    exact per-step recurrence of the depth, hence of ||e||;
//  - 3 points (L square): de/dt = L v = -lambda e, so the discrete trajectory
//    converges to e0 exp(-lambda t) at first order in dt.
// Plus the stop reasons and the row bookkeeping of a trial.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ibvs/scenario/config.hpp"
#include "ibvs/sim/trial.hpp"
#include "ibvs/random/ziggurat.hpp"
#include "ibvs/random/rng.hpp"
#include "support/cli.hpp"

using namespace ibvs;
using nlohmann::json;

namespace {

json square_config() {
  return json::parse(R"({
    "name": "test",
    "camera": {"fx": 800, "fy": 800, "cx": 320, "cy": 240, "width": 640, "height": 480},
    "points": [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]],
    "initial_pose": {"translation": [0, 0, 1.5], "thetau_deg": [0, 0, 0]},
    "desired_pose": {"translation": [0, 0, 1], "thetau_deg": [0, 0, 0]},
    "control": {"gain": 0.5, "dt": 0.04, "interaction": "current", "max_iterations": 5000, "tolerance": 1e-5},
    "estimator": {"type": "true"},
    "seed": 1
  })");
}

/// What a trial emitted, row by row.
struct Log final : TraceSink {
  std::vector<double> e_norm;
  std::vector<VecX> e, uv;
  std::vector<Twist> v;
  std::vector<SE3> cMo;
  std::vector<double> z0;
  void row(const Trial& t) override {
    e_norm.push_back(t.error_norm());
    e.push_back(t.workspace().e);
    uv.push_back(t.workspace().uv);
    v.push_back(t.velocity());
    cMo.push_back(t.cMo());
    z0.push_back(t.workspace().z[0]);
  }
};

struct Run {
  Config c;
  Log log;
  TrialResult r;
};

Run run(const Config& c, int max_rows = -1) {
  Run out{c, {}, {}};
  Workspace ws(out.c);
  const TrialSetup setup = TrialSetup::nominal(out.c);
  if (max_rows < 0) {
    out.r = run_trial(out.c, ws, setup, &out.log);
  } else {
    Trial t(out.c, ws, setup);
    while (out.log.e_norm.size() < static_cast<std::size_t>(max_rows) && t.step(&out.log) == Status::running) {
    }
    out.r.status = t.status();
    out.r.rows = t.rows();
  }
  return out;
}

bool all_in_image(const Pinhole& cam, const VecX& uv) {
  for (Eigen::Index i = 0; i < uv.size() / 2; ++i)
    if (!cam.in_image(uv.segment<2>(2 * i))) return false;
  return true;
}

}  // namespace

TEST_CASE("pure approach along the optical axis follows the exact depth recurrence", "[convergence]") {
  // Points P_i = (X_i, Y_i) on a plane parallel to the image at depth Z, desired
  // depth Z*. Then s = P/Z, e = (1/Z - 1/Z*) P, and the vz column of L is
  // s/Z = P/Z^2, so e = (Z - Z^2/Z*) L e_z lies in range(L) and
  // v = -lambda pinv(L) e = (0, 0, lambda Z (Z - Z*)/Z*, 0, 0, 0).
  // The camera translates by v dt: Z_{k+1} = Z_k - dt vz_k. With
  // u = 1/Z - 1/Z* and delta_k = lambda dt (Z_k - Z*)/Z*:
  //   u_{k+1} / u_k = 1 - lambda dt / (1 - delta_k)
  // which tends to 1 - lambda dt, and differs from exp(-lambda dt) by at most
  // lambda dt |delta_k| / (1 - delta_k) + (lambda dt)^2 / 2.
  for (double gain : {0.5, 2.0}) {
    for (double Z0 : {1.5, 0.7}) {
      json j = square_config();
      j["control"]["gain"] = gain;
      j["initial_pose"]["translation"] = {0, 0, Z0};
      const Config c = config::parse(j, "axial");
      const Run out = run(c);
      INFO("gain " << gain << ", Z0 " << Z0);
      REQUIRE(out.r.status == Status::converged);

      const long double lam = gain, dt = c.control.dt, Zs = 1.0L;
      const long double normP = std::sqrt(8 * 0.01L);
      long double Z = Z0;
      int expected_last = -1;
      const std::size_t rows = out.log.e_norm.size();
      for (std::size_t k = 0; k < rows; ++k) {
        INFO("k = " << k);
        const long double e_ref = std::abs(1 / Z - 1 / Zs) * normP;
        const long double vz = lam * Z * (Z - Zs) / Zs;
        CHECK(std::abs(out.log.e_norm[k] - e_ref) <= 1e-10L * e_ref + 1e-13L);
        CHECK(std::abs(out.log.v[k][2] - vz) <= 1e-10L * std::abs(vz) + 1e-13L);
        CHECK(out.log.v[k].tail<3>().norm() < 1e-13);
        CHECK(out.log.v[k].head<2>().norm() < 1e-13);
        CHECK(std::abs(out.log.z0[k] - Z) <= 1e-13L);
        if (expected_last < 0 && e_ref < c.tolerance) {
          // Not a borderline case: the recurrence is far from the threshold.
          REQUIRE(std::abs(e_ref - c.tolerance) > 1e-6L * c.tolerance);
          expected_last = static_cast<int>(k);
        }
        if (k + 1 < rows) {
          const long double delta = lam * dt * (Z - Zs) / Zs;
          const double ratio = out.log.e_norm[k + 1] / out.log.e_norm[k];
          const long double exact = std::abs(1 - lam * dt / (1 - delta));
          CHECK(std::abs(ratio - exact) <= 1e-8L);
          const long double bound = lam * dt * std::abs(delta) / (1 - delta) + lam * lam * dt * dt / 2 + 1e-8L;
          CHECK(std::abs(ratio - std::exp(-lam * dt)) <= bound);
        }
        Z -= dt * vz;
      }
      // It stops at the first row under the tolerance, which the recurrence predicts.
      CHECK(out.r.iterations == expected_last);
      CHECK(static_cast<int>(rows) == expected_last + 1);
    }
  }
}

TEST_CASE("three points: the error converges to e0 exp(-lambda t) at first order in dt", "[convergence]") {
  // With 3 points L is 6x6 and invertible, so along the true motion
  // de/dt = L v = -lambda L L^-1 e = -lambda e. Holding v for dt, the exact
  // step is e_{k+1} = (1 - lambda dt) e_k + O(dt^2) (local error O(dt^2)),
  // so max_k |e_k - e0 exp(-lambda t_k)| is O(dt): halving dt halves it, and
  // halves the one-step residual |e_1 - (1 - lambda dt) e0| / dt too.
  json j = square_config();
  j["points"] = json::parse("[[-0.1, -0.1, 0], [0.12, -0.08, 0], [0.02, 0.11, 0]]");
  j["initial_pose"] = json::parse(R"({"translation": [0.05, -0.03, 1.2], "thetau_deg": [5, -8, 20]})");
  j["control"]["gain"] = 1.0;
  j["control"]["tolerance"] = 1e-12;
  const double T = 2.0;
  std::vector<double> global, local;
  for (double dt : {0.01, 0.005, 0.0025}) {
    j["control"]["dt"] = dt;
    const Config c = config::parse(j, "three-points");
    const int steps = static_cast<int>(std::lround(T / dt));
    const Run out = run(c, steps + 1);
    REQUIRE(out.log.e.size() == static_cast<std::size_t>(steps + 1));
    const VecX& e0 = out.log.e[0];
    double worst = 0;
    for (int k = 0; k <= steps; ++k)
      worst = std::max(worst, (out.log.e[static_cast<std::size_t>(k)] - e0 * std::exp(-k * dt)).norm() / e0.norm());
    global.push_back(worst);
    local.push_back((out.log.e[1] - (1 - dt) * e0).norm() / e0.norm() / dt);
    // The decay is real and close to the prediction at every dt.
    CHECK(out.log.e.back().norm() < 0.2 * e0.norm());
    CHECK(worst < 0.05);
  }
  INFO("global errors " << global[0] << " " << global[1] << " " << global[2]);
  INFO("local residual / dt " << local[0] << " " << local[1] << " " << local[2]);
  for (std::size_t i = 0; i + 1 < global.size(); ++i) {
    CHECK(global[i] / global[i + 1] == Approx(2).epsilon(0.02));
    CHECK(local[i] / local[i + 1] == Approx(2).epsilon(0.02));
  }
}

TEST_CASE("interaction desired and mean converge on ViSP's tutorial", "[convergence]") {
  for (const char* mode : {"current", "desired", "mean"}) {
    const std::vector<std::string> overrides = {std::string("control.interaction=") + mode};
    const Config c = config::load(test::data_path("visp/visp-tutorial-constant.json"), overrides);
    const Run out = run(c);
    INFO("interaction " << mode << ": " << out.r.reason);
    CHECK(out.r.status == Status::converged);
    CHECK(out.r.final_error_norm < c.tolerance);
    CHECK(out.log.e_norm.back() < c.tolerance);
    CHECK(out.r.rows == out.r.iterations + 1);
  }
}

TEST_CASE("converged: the first row under the tolerance is the last", "[convergence]") {
  const Config c = config::load(test::data_path("visp/visp-tutorial-constant.json"));
  const Run out = run(c);
  REQUIRE(out.r.status == Status::converged);
  const auto& en = out.log.e_norm;
  CHECK(static_cast<int>(en.size()) == out.r.rows);
  CHECK(out.r.rows == out.r.iterations + 1);
  CHECK(en.back() < c.tolerance);
  for (std::size_t k = 0; k + 1 < en.size(); ++k) CHECK(en[k] >= c.tolerance);
  CHECK(out.r.final_error_norm == en.back());
}

TEST_CASE("max_iterations stops after row max_iterations", "[convergence]") {
  for (int m : {1, 10, 37}) {
    const std::vector<std::string> overrides = {"control.max_iterations=" + std::to_string(m)};
    const Config c = config::load(test::data_path("visp/visp-tutorial-constant.json"), overrides);
    const Run out = run(c);
    INFO("max_iterations " << m);
    CHECK(out.r.status == Status::max_iterations);
    CHECK(out.r.iterations == m);  // rows k = 0..m
    CHECK(out.r.rows == m + 1);
    CHECK(out.log.e_norm.size() == static_cast<std::size_t>(m + 1));
    CHECK(out.log.e_norm.back() >= c.tolerance);
  }
}

TEST_CASE("feature_lost when the path leaves the image, and the rows stop before it", "[convergence]") {
  // A gain of 60 with dt 0.04 (lambda dt = 2.4) overshoots: to first order
  // e_1 = (1 - 2.4) e_0, far outside a 640x480 image for the tutorial's error.
  const std::vector<std::string> overrides = {"control.gain=60"};
  const Config c = config::load(test::data_path("visp/visp-tutorial-constant.json"), overrides);
  const Run out = run(c);
  INFO(out.r.reason);
  REQUIRE(out.r.status == Status::feature_lost);
  REQUIRE(out.r.rows >= 1);
  CHECK(out.r.rows == out.r.iterations + 1);
  CHECK(out.log.e_norm.size() == static_cast<std::size_t>(out.r.rows));
  // Every row written saw all points inside the image...
  for (const VecX& uv : out.log.uv) CHECK(all_in_image(c.camera, uv));
  // ...and the motion commanded in the last one takes a point out of view
  // (the motion redone here from the logged row: cMo' = exp(v dt)^-1 cMo).
  const SE3 next = SE3::exp(out.log.v.back() * c.control.dt).inverse() * out.log.cMo.back();
  bool lost = false;
  for (Eigen::Index i = 0; i < c.points.cols(); ++i) lost |= !visible(c.camera, next.act(c.points.col(i)));
  CHECK(lost);
}

TEST_CASE("pixel noise is drawn u then v, point by point, from the trial's stream", "[convergence][noise]") {
  // The order is part of reproducibility: it must not depend on the compiler's
  // order of evaluating arguments. Expected row 0 from a second generator.
  json j = square_config();
  j["noise"] = {{"pixel_sigma", 0.7}};
  const Config noisy = config::parse(j, "noisy");
  j["noise"] = {{"pixel_sigma", 0.0}};
  const Config clean = config::parse(j, "clean");
  const Run a = run(noisy, 1), b = run(clean, 1);
  REQUIRE(a.log.uv.size() == 1);
  REQUIRE(b.log.uv.size() == 1);
  Rng rng(noisy.seed, 0);  // trial 0's in-trial stream; pixel noise takes the ziggurat's normals
  for (Eigen::Index i = 0; i < 4; ++i) {
    const double nu = ziggurat::normal(rng), nv = ziggurat::normal(rng);
    INFO("point " << i);
    CHECK(a.log.uv[0][2 * i] - b.log.uv[0][2 * i] == Approx(0.7 * nu).margin(1e-9));
    CHECK(a.log.uv[0][2 * i + 1] - b.log.uv[0][2 * i + 1] == Approx(0.7 * nv).margin(1e-9));
  }
}
