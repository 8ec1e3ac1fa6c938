// The camera the controller believes: a calibration error, a hand-eye error,
// radial distortion and quantized pixels, each against a computation by hand; zero errors give
// the bytes of a config without them; Monte Carlo draws of the calibration
// leave every trial's start as it was.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include <Eigen/SVD>

#include "ibvs/experiment/planning/draw.hpp"
#include "ibvs/features/interaction.hpp"
#include "ibvs/geometry/so3.hpp"
#include "ibvs/scenario/config.hpp"
#include "ibvs/sim/trial.hpp"
#include "support/scene.hpp"
#include "support/trace_rows.hpp"

using namespace ibvs;

namespace {

/// The shared scene with fy = 780 (fx != fy, so a swapped focal length would show) and 600 iterations.
nlohmann::json base() {
  auto j = test::four_point_scene();
  j["camera"]["fy"] = 780;
  j["control"]["max_iterations"] = 600;
  return j;
}

Config parse(const nlohmann::json& j) { return config::parse(j, "test.json"); }

using test::States;
States run(const Config& c, TrialResult* r = nullptr) { return test::run_states(c, r); }

std::vector<std::vector<std::string>> rows(const Config& c) {
  test::TraceRows t;
  Workspace ws(c);
  const TrialSetup setup = TrialSetup::nominal(c);
  run_trial(c, ws, setup, &t);
  return t.rows;
}

}  // namespace

TEST_CASE("zero calibration and hand-eye errors and no quantization give the bytes of a config without them",
          "[camera_errors]") {
  auto j = base();
  j["noise"] = {{"pixel_sigma", 0.4}};
  j["estimator"] = {{"type", "ekf"}};
  const auto plain = rows(parse(j));
  j["calibration_error"] = {{"fx_rel", 0}, {"fy_rel", 0}, {"cx_px", 0}, {"cy_px", 0}};
  j["hand_eye_error"] = {{"translation", {0, 0, 0}}, {"thetau_deg", {0, 0, 0}}};
  j["noise"]["quantization_px"] = 0;
  j["camera"]["kud"] = 0;
  j["camera"]["kdu"] = 0;
  CHECK(rows(parse(j)) == plain);
}

TEST_CASE("a calibration error: the twist is the one computed by hand from the believed camera", "[camera_errors]") {
  auto j = base();
  j["calibration_error"] = {{"fx_rel", 0.1}, {"fy_rel", -0.05}, {"cx_px", 8}, {"cy_px", -6}};
  const Config c = parse(j);
  TrialResult r;
  const States s = run(c, &r);
  CHECK(r.status == Status::converged);  // 10 % focal errors: IBVS still converges (Malis 2004)
  // Row 0 by hand: pixels of the true camera, read with the believed one.
  const double fx = 800, fy = 780, cx = 320, cy = 240;
  const double bfx = 880, bfy = 741, bcx = 328, bcy = 234;
  VecX sb(8), ssb(8), Z(4);
  for (int i = 0; i < 4; ++i) {
    const Vec3 X = c.cMo.act(c.points.col(i)), Xd = c.cdMo.act(c.points.col(i));
    const double u = cx + fx * X.x() / X.z(), v = cy + fy * X.y() / X.z();
    const double ud = cx + fx * Xd.x() / Xd.z(), vd = cy + fy * Xd.y() / Xd.z();
    sb[2 * i] = (u - bcx) / bfx, sb[2 * i + 1] = (v - bcy) / bfy;
    ssb[2 * i] = (ud - bcx) / bfx, ssb[2 * i + 1] = (vd - bcy) / bfy;
    Z[i] = X.z();  // the estimator is "true"
  }
  MatX6 L(8, 6);
  stack_interaction(sb, Z, L);
  const VecX e = sb - ssb;
  const Vec6 v = -0.6 * Eigen::JacobiSVD<MatX>(L, Eigen::ComputeThinU | Eigen::ComputeThinV).solve(e);
  CHECK((s.v[0] - v).norm() < 1e-12 * v.norm());
  // The servo converges where the believed image equals the goal read the same way: the true image.
  const SE3 end = s.pose.back();
  CHECK((end.translation() - c.cdMo.translation()).norm() < 1e-4);
}

TEST_CASE("a hand-eye error: the camera moves by the adjoint of the commanded twist", "[camera_errors]") {
  auto j = base();
  j["hand_eye_error"] = {{"translation", {0.02, -0.01, 0.03}}, {"thetau_deg", {0, 0, 30}}};
  const Config c = parse(j);
  TrialResult r;
  const States s = run(c, &r);
  CHECK(r.status == Status::converged);
  // Ad(cMc') = [R, [t]x R; 0, R], written out here from R and t.
  const Mat3 R = so3::exp(Vec3(0, 0, 30 * M_PI / 180));
  const Vec3 t(0.02, -0.01, 0.03);
  Mat6 Ad = Mat6::Zero();
  Ad.topLeftCorner<3, 3>() = R;
  Ad.topRightCorner<3, 3>() = so3::hat(t) * R;
  Ad.bottomRightCorner<3, 3>() = R;
  for (std::size_t k = 0; k + 1 < 5; ++k) {
    const SE3 expected = SE3::exp(Ad * s.v[k] * c.control.dt).inverse() * s.pose[k];
    CHECK((s.pose[k + 1].translation() - expected.translation()).norm() < 1e-14);
    CHECK((s.pose[k + 1].rotation() - expected.rotation()).norm() < 1e-14);
  }
}

TEST_CASE("Monte Carlo draws of the hand-eye error: spread as stated, the camera moves by the drawn adjoint",
          "[camera_errors][mc]") {
  auto j = base();
  j["monte_carlo"] = {{"initial_translation_sigma", 0.01}};
  j["hand_eye_error"] = {{"translation", {0.01, 0, 0}}, {"thetau_deg", {0, 0, 10}}};
  const Config plain = parse(j);
  j["monte_carlo"]["hand_eye_translation_sigma"] = 0.005;
  j["monte_carlo"]["hand_eye_rotation_sigma_deg"] = 2;
  const Config drawn = parse(j);
  const int n = 3000;
  Vec3 t_sum = Vec3::Zero(), t_sq = Vec3::Zero(), r_sum = Vec3::Zero(), r_sq = Vec3::Zero();
  for (int k = 0; k < n; ++k) {
    const TrialSetup a = experiment::trial_setup(plain, k), b = experiment::trial_setup(drawn, k);
    REQUIRE(a.cMo.translation() == b.cMo.translation());  // drawn after the start
    REQUIRE(b.hand_eye_error);
    // t <- t + sigma_t n, R <- exp(sigma_r n) R: the offsets from the nominal pose.
    const Vec3 dt = b.hand_eye.translation() - plain.hand_eye.translation();
    const Vec3 dr = so3::log(b.hand_eye.rotation() * plain.hand_eye.rotation().transpose());
    t_sum += dt, t_sq += dt.cwiseAbs2(), r_sum += dr, r_sq += dr.cwiseAbs2();
  }
  const double sr = 2 * M_PI / 180;
  for (int a = 0; a < 3; ++a) {
    CHECK(std::abs(t_sum[a] / n) < 4 * 0.005 / std::sqrt(n));
    CHECK(std::sqrt(t_sq[a] / n) == Approx(0.005).epsilon(0.06));
    CHECK(std::abs(r_sum[a] / n) < 4 * sr / std::sqrt(n));
    CHECK(std::sqrt(r_sq[a] / n) == Approx(sr).epsilon(0.06));
  }
  // Trial 5 moves by Ad(its drawn cMc') of the commanded twist, written out from R and t.
  const TrialSetup b = experiment::trial_setup(drawn, 5);
  test::States st;
  Workspace ws(drawn);
  (void)run_trial(drawn, ws, b, &st);
  const Mat3& R = b.hand_eye.rotation();
  const Vec3& t = b.hand_eye.translation();
  Mat6 Ad = Mat6::Zero();
  Ad.topLeftCorner<3, 3>() = R;
  Ad.topRightCorner<3, 3>() = so3::hat(t) * R;
  Ad.bottomRightCorner<3, 3>() = R;
  REQUIRE(st.pose.size() > 5);
  for (std::size_t k = 0; k + 1 < 5; ++k) {
    const SE3 expected = SE3::exp(Ad * st.v[k] * drawn.control.dt).inverse() * st.pose[k];
    CHECK((st.pose[k + 1].translation() - expected.translation()).norm() < 1e-14);
    CHECK((st.pose[k + 1].rotation() - expected.rotation()).norm() < 1e-14);
  }
}

TEST_CASE("quantized pixels: every measured coordinate is on the grid, with noise", "[camera_errors]") {
  for (const double q : {1.0, 0.25, 3.0}) {
    INFO("quantization_px " << q);
    auto j = base();
    j["noise"] = {{"pixel_sigma", 0.3}, {"quantization_px", q}};
    j["control"]["max_iterations"] = 60;
    const States s = run(parse(j));
    REQUIRE(s.uv.size() > 10);
    for (const VecX& uv : s.uv)
      for (Eigen::Index i = 0; i < uv.size(); ++i) CHECK(std::remainder(uv[i], q) == 0);
  }
}

TEST_CASE("Monte Carlo calibration draws: log-normal focal errors, the starts unchanged", "[camera_errors]") {
  auto j = base();
  j["monte_carlo"] = {{"initial_translation_sigma", 0.02}};
  const Config plain = parse(j);
  j["monte_carlo"]["calibration_focal_sigma"] = 0.05;
  j["monte_carlo"]["calibration_center_sigma_px"] = 4;
  const Config drawn = parse(j);
  double s2 = 0, c2 = 0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const TrialSetup a = experiment::trial_setup(plain, k), b = experiment::trial_setup(drawn, k);
    CHECK(a.cMo.translation() == b.cMo.translation());  // common random numbers
    CHECK(a.believed.fx == 800);
    s2 += std::pow(std::log(b.believed.fx / 800), 2) + std::pow(std::log(b.believed.fy / 780), 2);
    c2 += std::pow(b.believed.cx - 320, 2) + std::pow(b.believed.cy - 240, 2);
  }
  CHECK(std::sqrt(s2 / (2 * n)) == Approx(0.05).epsilon(0.05));
  CHECK(std::sqrt(c2 / (2 * n)) == Approx(4).epsilon(0.05));
}

TEST_CASE("radial distortion: the pixels are the lens's, read back through the believed model", "[camera_errors]") {
  // By hand, from each row's pose: x = X/Z, u = cx + fx x (1 + kud r^2) (ViSP's
  // meter-to-pixel conversion with distortion); s = x_d (1 + kdu r_d^2) for the
  // pinhole reading x_d of that pixel (its pixel-to-meter conversion).
  for (const double kdu : {0.0, 0.28}) {
    INFO("kdu " << kdu);
    auto j = base();
    j["camera"]["kud"] = -0.25;
    j["camera"]["kdu"] = kdu;
    j["control"]["max_iterations"] = 80;
    const Config c = parse(j);
    const States st = run(c);
    REQUIRE(st.uv.size() > 50);
    for (std::size_t k = 0; k < st.uv.size(); ++k) {
      for (Eigen::Index i = 0; i < c.points.cols(); ++i) {
        const Vec3 X = st.pose[k].act(c.points.col(i));
        const double x = X.x() / X.z(), y = X.y() / X.z(), r2 = x * x + y * y;
        const double u = 320 + 800 * x * (1 - 0.25 * r2), v = 240 + 780 * y * (1 - 0.25 * r2);
        CHECK(st.uv[k][2 * i] == Approx(u).epsilon(1e-13));
        CHECK(st.uv[k][2 * i + 1] == Approx(v).epsilon(1e-13));
        const double xd = (u - 320) / 800, yd = (v - 240) / 780, rd2 = xd * xd + yd * yd;
        CHECK(st.s[k][2 * i] == Approx(xd * (1 + kdu * rd2)).epsilon(1e-12));
        CHECK(st.s[k][2 * i + 1] == Approx(yd * (1 + kdu * rd2)).epsilon(1e-12));
      }
    }
  }
}

TEST_CASE("radial distortion: the servo still reaches the desired pose, read through any model", "[camera_errors]") {
  // The goal image is read through the same lens and model as the current one,
  // and both maps are one-to-one near the centre: s = s* only at the goal pose.
  for (const double kdu : {0.0, 0.28, -0.2}) {
    INFO("kdu " << kdu);
    auto j = base();
    j["camera"]["kud"] = -0.25;
    j["camera"]["kdu"] = kdu;
    j["control"]["max_iterations"] = 2000;
    const Config c = parse(j);
    TrialResult r;
    const States st = run(c, &r);
    REQUIRE(r.status == Status::converged);
    const SE3 err = st.pose.back() * c.cdMo.inverse();
    CHECK(err.translation().norm() < 1e-4);
    CHECK(so3::log(err.rotation()).norm() < 1e-4);
  }
}
