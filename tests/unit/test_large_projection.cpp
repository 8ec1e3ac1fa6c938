// The large projection law and the active-estimation term.
// Expected values: the projector's algebraic identities; the error-norm rate
// taken by moving the real camera a small step and differencing ||e|| (the
// projection, not the formula); closed forms of the excitation; the fade and
// limit rules from their definitions; and whole trials on the shipped scenes.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ibvs/scenario/config.hpp"
#include "ibvs/control/active_estimation.hpp"
#include "ibvs/control/large_projection.hpp"
#include "ibvs/features/interaction.hpp"
#include "ibvs/geometry/rotation.hpp"
#include "ibvs/geometry/se3.hpp"
#include "ibvs/random/rng.hpp"
#include "ibvs/sim/trial.hpp"
#include "support/cli.hpp"

using namespace ibvs;
using nlohmann::json;

namespace {

/// A generic scene: 4 points seen from a rotated, translated camera.
struct Scene {
  Points3 P{3, 4};
  SE3 cMo, cdMo;
  VecX s, z, s_star, z_star, e;
  MatX6 L;

  explicit Scene(const SE3& pose) : cMo(pose) {
    P << -0.1, 0.1, 0.1, -0.1, -0.1, -0.1, 0.1, 0.1, 0, 0, 0.02, 0;
    cdMo = SE3(Mat3::Identity(), Vec3(0, 0, 1));
    image(cdMo, s_star, z_star);
    image(cMo, s, z);
    e = s - s_star;
    L.resize(8, 6);
    stack_interaction(s, z, L);
  }
  void image(const SE3& pose, VecX& ss, VecX& zz) const {
    Points3 X(3, 4);
    ss.resize(8);
    zz.resize(4);
    for (int i = 0; i < 4; ++i) X.col(i) = pose.act(P.col(i));
    project(X, ss, zz);
  }
  /// ||e|| after moving the camera by exp(v h): cMo <- exp(v h)^-1 cMo.
  double error_after(const Twist& v, double h) const {
    VecX s2, z2;
    image(SE3::exp(v * h).inverse() * cMo, s2, z2);
    return (s2 - s_star).norm();
  }
};

SE3 pose_of(const Vec3& t, const Vec3& thetau) { return SE3(rotation::from_thetau(thetau), t); }

Twist random_twist(Rng& rng) {
  Twist z;
  for (int j = 0; j < 6; ++j) z[j] = rng.normal();
  return z;
}

json approach(const std::string& estimator) {
  auto j = json::parse(R"({
    "name": "approach",
    "camera": {"fx": 800, "fy": 800, "cx": 320, "cy": 240, "width": 640, "height": 480},
    "points": [[-0.05, -0.05, 0], [0.05, -0.05, 0], [0.05, 0.05, 0], [-0.05, 0.05, 0]],
    "initial_pose": {"translation": [0, 0, 1.2], "thetau_deg": [0, 0, 0]},
    "desired_pose": {"translation": [0, 0, 0.4], "thetau_deg": [0, 0, 0]},
    "control": {"gain": 0.5, "dt": 0.04, "max_iterations": 800, "tolerance": 1e-5,
                "law": "large_projection"},
    "seed": 1
  })");
  j["estimator"] = json::parse(estimator);
  return j;
}

struct Depths final : TraceSink {
  std::vector<double> err, excitation, null_norm;
  std::vector<Twist> v;
  void row(const Trial& t) override {
    err.push_back(t.last_row().depth_error_pct.first);
    excitation.push_back(t.excitation());
    null_norm.push_back(t.null_velocity_norm());
    v.push_back(t.velocity());
  }
};

Depths run(const json& j, TrialResult* out = nullptr) {
  const Config c = config::parse(j, "test.json");
  Workspace ws(c);
  const TrialSetup setup = TrialSetup::nominal(c);
  Depths d;
  const TrialResult r = run_trial(c, ws, setup, &d);
  if (out) *out = r;
  return d;
}

}  // namespace

TEST_CASE("large projection: P is the orthogonal projector that annihilates L^T e", "[control][large_projection]") {
  Rng rng(7, 0);
  for (int trial = 0; trial < 20; ++trial) {
    MatX6 L(8, 6);
    VecX e(8);
    for (int r = 0; r < 8; ++r) {
      e[r] = rng.normal();
      for (int c = 0; c < 6; ++c) L(r, c) = rng.normal();
    }
    const NormTask t = norm_task(L, e);
    REQUIRE(t.defined);
    const Mat6 P = norm_projector(t);
    const Vec6 g = L.transpose() * e;
    CHECK((P * g).norm() <= 1e-12 * g.norm());
    CHECK((P * P - P).norm() <= 1e-13);
    CHECK((P - P.transpose()).norm() <= 1e-15);
    CHECK(P.trace() == Approx(5).margin(1e-12));  // rank 5: the null space of a 1-D task

    // The norm velocity: d||e||/dt = e^T L v / ||e|| = -lambda ||e||, and it is
    // the least-norm such twist (no component in the null space).
    const double lambda = 0.7;
    const Twist v = norm_velocity(t, lambda);
    CHECK(e.dot(L * v) / e.norm() == Approx(-lambda * e.norm()).epsilon(1e-12));
    CHECK((P * v).norm() <= 1e-12 * v.norm());
  }
}

TEST_CASE("large projection: a null-space twist leaves the rate of ||e|| unchanged (finite differences)",
          "[control][large_projection]") {
  // With the true L (true depths), the rate of ||e|| under v is e^T L v / ||e||;
  // taken here by moving the camera a small step h and differencing ||e||.
  const Scene sc(pose_of(Vec3(0.05, -0.03, 1.4), Vec3(0.1, -0.15, 0.3)));
  const NormTask t = norm_task(sc.L, sc.e);
  const Mat6 P = norm_projector(t);
  const double lambda = 0.5, h = 1e-6;
  const Twist v = norm_velocity(t, lambda);
  const double e0 = sc.e.norm();
  const auto rate = [&](const Twist& w) { return (sc.error_after(w, h) - sc.error_after(w, -h)) / (2 * h); };
  CHECK(rate(v) == Approx(-lambda * e0).epsilon(1e-6));
  Rng rng(3, 0);
  for (int i = 0; i < 5; ++i) {
    const Twist z = random_twist(rng);
    CHECK(rate(v + P * z) == Approx(-lambda * e0).epsilon(1e-6));
    // Without the projector z changes the rate: the check above can fail.
    CHECK(std::abs(rate(v + z) + lambda * e0) > 1e-3);
  }
}

TEST_CASE("large projection: the switch is Marey & Chaumette's sigmoid between the thresholds",
          "[control][large_projection]") {
  CHECK(switch_weight(0.0, 0.02, 0.2) == 0);
  CHECK(switch_weight(0.02, 0.02, 0.2) == 0);
  CHECK(switch_weight(0.2, 0.02, 0.2) == 1);
  CHECK(switch_weight(3.0, 0.02, 0.2) == 1);
  CHECK(switch_weight(0.11, 0.02, 0.2) == Approx(0.5));  // the midpoint
  CHECK(switch_weight(0.02 + 1e-12, 0.02, 0.2) == Approx(1 / (1 + std::exp(6.0))));
  double prev = 0;
  for (double r = 0.02; r <= 0.2; r += 0.001) {
    const double w = switch_weight(r, 0.02, 0.2);
    CHECK(w >= prev);
    prev = w;
  }
}

TEST_CASE("active estimation: the excitation is |A_i v_t|^2, zero along the ray", "[control][active]") {
  const Vec2 s(0.1, -0.2);
  Twist v = Twist::Zero();
  v.head<3>() = 0.3 * Vec3(0.1, -0.2, 1);  // along the ray of (x, y)
  v.tail<3>() = Vec3(1, 2, 3);             // rotation does not enter
  CHECK(point_excitation(s, v) == Approx(0).margin(1e-18));
  v.head<3>() = Vec3(0.2, 0, 0);  // lateral: Omega = (-vx, -vy) + (x, y) vz
  CHECK(point_excitation(s, v) == Approx(0.04));
  v.head<3>() = Vec3(0.2, 0.1, 0.5);
  CHECK(point_excitation(s, v) == Approx(std::pow(0.1 * 0.5 - 0.2, 2) + std::pow(-0.2 * 0.5 - 0.1, 2)));
  VecX st(4);
  st << 0.1, -0.2, 0, 0;
  CHECK(excitation(st, v) == Approx(std::min(point_excitation(st.head<2>(), v), 0.2 * 0.2 + 0.1 * 0.1)));
}

TEST_CASE("active estimation: z lies in the null space and reaches the target within the speed cap",
          "[control][active]") {
  const Scene sc(pose_of(Vec3(0.02, 0.01, 1.2), Vec3(0, 0, 0.1)));
  const NormTask t = norm_task(sc.L, sc.e);
  const Mat6 P = norm_projector(t);
  const Twist v_task = norm_velocity(t, 0.5);
  VecX u = VecX::Constant(4, 0.5);
  ActiveEstimation a;
  a.enabled = true;
  a.target_excitation = 0.0025;
  a.max_speed = 0.2;  // loose: the target is reached
  Twist dir = Twist::Zero();
  const Twist z = active_velocity(a, sc.s, u, 1.0, P, v_task, dir);
  REQUIRE(z.norm() > 0);
  CHECK((P * z - z).norm() <= 1e-12 * z.norm());
  CHECK(excitation(sc.s, v_task + z) >= a.target_excitation * (1 - 1e-9));
  CHECK(excitation(sc.s, v_task) < a.target_excitation);
  // The smallest such speed: a little less misses the target.
  CHECK(excitation(sc.s, v_task + 0.99 * z) < a.target_excitation);

  // Capped: |z_t| is at most max_speed.
  a.max_speed = 0.01;
  Twist dir2 = Twist::Zero();
  const Twist zc = active_velocity(a, sc.s, u, 1.0, P, v_task, dir2);
  CHECK(zc.head<3>().norm() == Approx(0.01).epsilon(1e-12));

  // The sign persists: a previous direction decides it.
  Twist dir3 = -dir;
  const Twist z3 = active_velocity(a, sc.s, u, 1.0, P, v_task, dir3);
  CHECK(z3.dot(zc) < 0);

  // The fade scales it; off, no uncertainty or disabled: zero.
  Twist dir4 = Twist::Zero();
  CHECK((active_velocity(a, sc.s, u, 0.5, P, v_task, dir4) - 0.5 * zc).norm() <= 1e-15);
  CHECK(active_velocity(a, sc.s, u, 0.0, P, v_task, dir4).norm() == 0);
  a.enabled = false;
  CHECK(active_velocity(a, sc.s, u, 1.0, P, v_task, dir4).norm() == 0);
}

TEST_CASE("active estimation: the fade rule", "[control][active]") {
  CHECK(active_fade(0.03, 0.01) == 1);
  CHECK(active_fade(0.015, 0.01) == Approx(0.5));
  CHECK(active_fade(0.01, 0.01) == 0);
  CHECK(active_fade(std::nan(""), 0.01) == 0);
}

TEST_CASE("large projection: with z = 0 the servo converges on the shipped scenes", "[control][large_projection]") {
  // The norm law is slower than the classic one (up to 25% more iterations
  // here), hence the longer horizon. Not configs/rvc3/true.json: there (6 m
  // away, gain 2) the gradient direction L^T e is dominated by rotation and a
  // point leaves the image at iteration 15 (docs/active-estimation.md, Limits).
  for (const char* path : {"configs/visp-tutorial.json", "configs/paper/true.json", "configs/six-points.json",
                           "configs/rotation-z-large.json"}) {
    INFO(path);
    const std::vector<std::string> set = {"control.law=\"large_projection\"", "control.large_projection.primary=\"norm\"",
                                          "noise.pixel_sigma=0", "control.max_iterations=2000"};
    const Config c = config::load(test::source_path(path), set);
    Workspace ws(c);
    const TrialResult r = run_trial(c, ws, TrialSetup::nominal(c));
    CHECK(r.status == Status::converged);
  }
}

TEST_CASE("large projection: the classic primary with z = 0 is the classic law, bit for bit",
          "[control][large_projection]") {
  for (const char* path : {"configs/rvc3/true.json", "configs/paper/ekf.json"}) {
    INFO(path);
    const std::vector<std::string> lp = {"control.law=\"large_projection\"",
                                         "control.large_projection.primary=\"classic\""};
    const Config cl = config::load(test::source_path(path)), cp = config::load(test::source_path(path), lp);
    Depths a, b;
    Workspace wa(cl), wb(cp);
    const TrialResult ra = run_trial(cl, wa, TrialSetup::nominal(cl), &a);
    const TrialResult rb = run_trial(cp, wb, TrialSetup::nominal(cp), &b);
    CHECK(ra.status == rb.status);
    REQUIRE(a.v.size() == b.v.size());
    for (std::size_t k = 0; k < a.v.size(); ++k) REQUIRE(a.v[k] == b.v[k]);
  }
}

TEST_CASE("active estimation: with the classic primary the servo converges on RVC",
          "[control][active]") {
  // The norm law loses a point on this scene (docs/active-estimation.md); the
  // classic primary keeps the classic path and adds the null-space term.
  const std::vector<std::string> set = {"control.large_projection.primary=\"classic\"", "noise.pixel_sigma=0"};
  const Config c = config::load(test::source_path("configs/active/rvc3-ekf.json"), set);
  REQUIRE(c.control.active.enabled);
  Depths d;
  Workspace ws(c);
  const TrialResult r = run_trial(c, ws, TrialSetup::nominal(c), &d);
  CHECK(r.status == Status::converged);
  // Here the task's own motion excites depth above the target from the first
  // iteration, so the active term rightly adds nothing there.
  CHECK(d.excitation[0] >= c.control.active.target_excitation);
  CHECK(d.null_norm[0] == 0);
}

TEST_CASE("large projection: far from the goal ||e|| decays at the norm law's rate", "[control][large_projection]") {
  // While the switch is 1, d||e||/dt = -lambda ||e|| with the true L. With a
  // small dt (the continuous regime: the twist held over a step barely turns)
  // the per-step rate -ln(||e_k+1|| / ||e_k||) / dt is lambda up to O(dt).
  auto j = approach(R"({"type": "true"})");
  j["initial_pose"]["thetau_deg"] = {5, -5, 20};
  j["initial_pose"]["translation"] = {0.05, -0.02, 1.2};
  j["control"]["dt"] = 1e-4;
  j["control"]["large_projection"] = {{"switch_high", 0.05}, {"switch_low", 0.01}, {"primary", "norm"}};
  const Config c = config::parse(j, "test.json");
  Workspace ws(c);
  const TrialSetup setup = TrialSetup::nominal(c);
  std::vector<double> en;
  struct Sink final : TraceSink {
    std::vector<double>* en;
    void row(const Trial& t) override { en->push_back(t.error_norm()); }
  } sink;
  sink.en = &en;
  Trial t(c, ws, setup);
  while (t.step(&sink) == Status::running && en.size() < 100) {
  }
  REQUIRE(en.size() >= 100);
  for (std::size_t k = 0; k + 1 < 100; ++k) CHECK(-std::log(en[k + 1] / en[k]) / 1e-4 == Approx(0.5).epsilon(0.02));
}

TEST_CASE("large projection: the default law keeps the classic pace and does not chatter", "[control][large_projection]") {
  // An approach (2.2 m -> 0.7 m, offset and turned, gain 0.5, ekf with a 1 m
  // prior): the norm law's twist flips sign from one iteration to the next
  // there, and it needs far more iterations than the classic law. The default
  // must converge within 5% of the classic law's iterations, with and without
  // the active term, and its twist must not alternate in sign.
  auto j = approach(R"({"type": "ekf", "prior_depth": 1.0, "prior_depth_sigma": 0.5})");
  j["initial_pose"] = {{"translation", {0.1, -0.05, 2.2}}, {"thetau_deg", {4, -3, 15}}};
  j["desired_pose"] = {{"translation", {0, 0, 0.7}}, {"thetau_deg", {0, 0, 0}}};
  j["control"]["max_iterations"] = 1500;
  const auto flips = [](const std::vector<Twist>& v) {  // sign changes of v_y and w_x over 50 iterations
    int n = 0;
    for (std::size_t k = 1; k < 50 && k < v.size(); ++k)
      for (int c : {1, 3}) n += (v[k][c] * v[k - 1][c] < 0);
    return n;
  };
  auto classic = j;
  classic["control"]["law"] = "classic";
  auto norm = j;
  norm["control"]["large_projection"] = {{"primary", "norm"}};
  auto active = j;
  active["control"]["active_estimation"] = {{"enabled", true}};
  TrialResult rc, rd, rn, ra;
  const Depths c = run(classic, &rc), d = run(j, &rd), n = run(norm, &rn), a = run(active, &ra);
  REQUIRE(rc.status == Status::converged);
  // The scene is one where the choice matters: the norm law chatters and is slow.
  CHECK(flips(n.v) > 10);
  CHECK(rn.iterations > 1.2 * rc.iterations);
  for (const auto* r : {&rd, &ra}) {
    CHECK(r->status == Status::converged);
    CHECK(r->iterations <= 1.05 * rc.iterations);
  }
  CHECK(flips(d.v) <= flips(c.v));
  CHECK(flips(a.v) <= flips(c.v) + 2);
}

TEST_CASE("active estimation: degrades to the plain law for an estimator with no uncertainty", "[control][active]") {
  auto plain = approach(R"({"type": "desired"})");
  auto active = plain;
  active["control"]["active_estimation"] = {{"enabled", true}};
  TrialResult ra, rp;
  const Depths a = run(active, &ra), p = run(plain, &rp);
  REQUIRE(a.v.size() == p.v.size());
  for (std::size_t k = 0; k < a.v.size(); ++k) REQUIRE(a.v[k] == p.v[k]);
  for (double n : a.null_norm) CHECK(n == 0);
}

TEST_CASE("active estimation: on a pure approach it excites depth and the ekf and observer settle sooner",
          "[control][active]") {
  // The shipped approach scenes (docs/active-estimation.md), noise-free, from
  // the nominal start; the same law with the active term off is the baseline.
  for (const char* path : {"configs/active/approach-ekf.json", "configs/active/approach-observer.json"}) {
    INFO(path);
    const std::vector<std::string> on = {"noise.pixel_sigma=0"},
                                   off = {"noise.pixel_sigma=0", "control.active_estimation.enabled=false"};
    const Config ca = config::load(test::source_path(path), on), cp = config::load(test::source_path(path), off);
    REQUIRE(ca.control.active.enabled);
    Depths a, p;
    Workspace wa(ca), wp(cp);
    const TrialResult ra = run_trial(ca, wa, TrialSetup::nominal(ca), &a);
    (void)run_trial(cp, wp, TrialSetup::nominal(cp), &p);
    CHECK(ra.status == Status::converged);  // the price is paid, the servo still converges
    // The approach's own excitation is small; the active term lifts it.
    CHECK(a.excitation[5] > 3 * p.excitation[5]);
    CHECK(a.null_norm[5] > 0);
    // Settled: the first iteration after which the mean depth error stays
    // below 1% (the trace's length when it never does).
    const auto settle = [](const std::vector<double>& err) {
      std::size_t k = err.size();
      while (k > 0 && err[k - 1] < 1.0) --k;
      return k;
    };
    CHECK(2 * settle(a.err) <= settle(p.err));
  }
}

TEST_CASE("active estimation: a config error names the key when the law has no null space", "[control][active][cli]") {
  auto j = approach(R"({"type": "ekf"})");
  j["control"]["law"] = "classic";
  j["control"]["active_estimation"] = {{"enabled", true}};
  try {
    (void)config::parse(j, "bad.json");
    FAIL("accepted active estimation with the classic law");
  } catch (const std::exception& ex) {
    const std::string m = ex.what();
    CHECK(m.find("/control/active_estimation/enabled") != std::string::npos);
    CHECK(m.find("large_projection") != std::string::npos);
  }
}
