// The feature layer: each family's analytic interaction matrix against numeric
// differentiation of its features under a small camera motion; the generic
// loop against the Cartesian closed-form path; the camera retreat that polar
// and spherical points avoid; the measured pose's noise; what validate refuses.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "ibvs/config/diagnostics.hpp"
#include "ibvs/features/interaction.hpp"
#include "ibvs/features/plane.hpp"
#include "ibvs/features/point_features.hpp"
#include "ibvs/features/pose_features.hpp"
#include "ibvs/geometry/so3.hpp"
#include "ibvs/random/rng.hpp"
#include "ibvs/scenario/config.hpp"
#include "ibvs/sim/trial.hpp"
#include "support/cli.hpp"
#include "support/scene.hpp"

using namespace ibvs;

namespace {

/// Camera-frame point after the camera moved by exp(v h): X' = exp(v h)^-1 X (spec, "Kinematics").
Vec3 moved(const Vec3& X, const Twist& v, double h) { return SE3::exp(v * h).inverse().act(X); }

/// Central difference of f(X') in h, for a unit twist along column j.
template <class F>
Vec2 rate(const Vec3& X, int j, F f, double h = 1e-6) {
  const Twist v = Twist::Unit(j);
  return (f(moved(X, v, h)) - f(moved(X, v, -h))) / (2 * h);
}

std::vector<Vec3> sample_points() {
  std::vector<Vec3> pts = {{0.1, -0.2, 0.5}, {-0.3, 0.25, 2.0}, {0.5, 0.4, 0.8}, {-1.0, -0.7, 3}, {0.02, 0.9, 0.3}};
  Rng rng(41, 0);
  for (int i = 0; i < 10; ++i) pts.emplace_back(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0.3, 4));
  return pts;
}

nlohmann::json base_config() { return test::four_point_scene(); }

struct Run {
  std::vector<Twist> v;
  std::vector<SE3> pose;
  std::vector<VecX> f;  // the family's features (s for Cartesian points)
  TrialResult r;
};

Run run(const Config& c) {
  struct Sink final : TraceSink {
    Run* out;
    void row(const Trial& t) override {
      out->v.push_back(t.velocity());
      out->pose.push_back(t.cMo());
      out->f.push_back(t.workspace().cartesian ? t.workspace().s : t.workspace().f);
    }
  } sink;
  Run out;
  sink.out = &out;
  Workspace ws(c);
  const TrialSetup setup = TrialSetup::nominal(c);
  out.r = run_trial(c, ws, setup, &sink);
  return out;
}

Config parse(const nlohmann::json& j) { return config::parse(j, "test.json"); }

/// The Cartesian family with its closed-form path turned off: the generic loop on the same features.
class GenericPoints final : public FeatureSet {
 public:
  std::string_view family() const override { return "points"; }
  Eigen::Index rows(Eigen::Index n) const override { return 2 * n; }
  std::string column(Eigen::Index j) const override { return "f_" + std::to_string(j); }
  void features(const FeatureView& v, FeatureWork*, Eigen::Ref<VecX> s) const override { s = v.s; }
  void interaction(const FeatureView& v, const VecX& s, FeatureWork*, Eigen::Ref<MatX6> L) const override {
    for (Eigen::Index i = 0; i < v.z.size(); ++i)
      L.middleRows<2>(2 * i) = interaction_matrix(s[2 * i], s[2 * i + 1], v.z[i]);
  }
};

}  // namespace

TEST_CASE("polar points: L matches numeric differentiation of (rho, theta)", "[features]") {
  for (const Vec3& X : sample_points()) {
    INFO("X_c = " << X.transpose());
    const Vec2 p = polar_point(X.x() / X.z(), X.y() / X.z());
    const Mat26 L = polar_interaction(p[0], p[1], X.z());
    for (int j = 0; j < 6; ++j) {
      const Vec2 d = rate(X, j, [](const Vec3& Y) { return polar_point(Y.x() / Y.z(), Y.y() / Y.z()); });
      INFO("column " << j);
      CHECK((L.col(j) - d).norm() < 1e-7 * (1 + d.norm()));
    }
  }
}

TEST_CASE("spherical points: L matches numeric differentiation of (phi, theta)", "[features]") {
  for (const Vec3& X : sample_points()) {
    INFO("X_c = " << X.transpose());
    const Vec2 p = sphere_point(X.x() / X.z(), X.y() / X.z());
    // Independently of sphere_point: phi = atan2(Y, X), theta = acos(Z / |X|).
    CHECK(p[0] == Approx(std::atan2(X.y(), X.x())));
    CHECK(p[1] == Approx(std::acos(X.z() / X.norm())));
    const Mat26 L = sphere_interaction(p[0], p[1], X.norm());
    for (int j = 0; j < 6; ++j) {
      const Vec2 d = rate(X, j, [](const Vec3& Y) { return Vec2(std::atan2(Y.y(), Y.x()), std::acos(Y.z() / Y.norm())); });
      INFO("column " << j);
      CHECK((L.col(j) - d).norm() < 1e-7 * (1 + d.norm()));
    }
  }
}

TEST_CASE("theta-u of cdRc: L_w matches numeric differentiation", "[features]") {
  // cdMc = cdMw wMc and wMc <- wMc exp(v h): cdRc' = cdRc exp([w] h).
  Rng rng(43, 0);
  for (int trial = 0; trial < 20; ++trial) {
    Vec3 axis(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const double angle = trial == 0 ? 1e-9 : trial == 1 ? 3.0 : rng.uniform(0, 3.0);
    const Vec3 tu = axis.normalized() * angle;
    const Mat3 R = so3::exp(tu);
    const Mat3 Lw = thetau_interaction(tu);
    for (int j = 0; j < 3; ++j) {
      const double h = 1e-6;
      const Vec3 w = Vec3::Unit(j);
      const Vec3 d = (so3::log(R * so3::exp(w * h)) - so3::log(R * so3::exp(-w * h))) / (2 * h);
      INFO("angle " << angle << ", column " << j);
      CHECK((Lw.col(j) - d).norm() < 1e-6 * (1 + d.norm()));
    }
  }
}

TEST_CASE("2 1/2 D: the depth rows match numeric differentiation of Z and log Z", "[features]") {
  for (const Vec3& X : sample_points()) {
    const double x = X.x() / X.z(), y = X.y() / X.z(), Z = X.z();
    Eigen::Matrix<double, 1, 6> Lz, Llog;
    Lz << 0, 0, -1, -y * Z, x * Z, 0;  // the family's rows, written from vpFeaturePoint3D
    Llog << 0, 0, -1 / Z, -y, x, 0;
    for (int j = 0; j < 6; ++j) {
      const Vec2 d = rate(X, j, [](const Vec3& Y) { return Vec2(Y.z(), std::log(Y.z())); });
      CHECK(Lz(j) == Approx(d[0]).margin(1e-7));
      CHECK(Llog(j) == Approx(d[1]).margin(1e-7));
    }
  }
  // The same rows in the loop: a run's measured Z falls as L predicts, checked by the ViSP traces
  // (test_visp_features.cpp); here only that the config reaches them.
  auto j = base_config();
  j["features"] = {{"type", "2half"}, {"point", 2}, {"depth", "log_ratio"}};
  const Run r = run(parse(j));
  CHECK(r.r.status == Status::converged);
  CHECK(r.f.back()[2] == Approx(0).margin(1e-5));  // log(Z / Z*) -> 0
}

TEST_CASE("the generic loop equals the Cartesian closed-form path on the same points", "[features]") {
  for (const char* mode : {"current", "desired", "mean"}) {
    INFO(mode);
    auto j = base_config();
    j["control"]["interaction"] = mode;
    Config fast = parse(j);
    Config generic = fast;
    generic.features = std::make_shared<GenericPoints>();
    const Run a = run(fast), b = run(generic);
    REQUIRE(a.v.size() == b.v.size());
    CHECK(a.r.status == Status::converged);
    double dv = 0, dp = 0;
    for (std::size_t k = 0; k < a.v.size(); ++k) {
      dv = std::max(dv, (a.v[k] - b.v[k]).cwiseAbs().maxCoeff());
      dp = std::max(dp, (a.pose[k].translation() - b.pose[k].translation()).cwiseAbs().maxCoeff());
    }
    CHECK(dv < 1e-12);
    CHECK(dp < 1e-12);
  }
}

TEST_CASE("a 170 deg turn about the optical axis: Cartesian points retreat, polar and spherical do not",
          "[features]") {
  const Config cart = config::load(test::source_path("configs/features/retreat-cartesian.json"));
  const Run a = run(cart);
  double tz_max = 0;
  for (const SE3& p : a.pose) tz_max = std::max(tz_max, p.translation().z());
  CHECK(a.r.status == Status::converged);
  CHECK(tz_max > 5);  // the object goes from 1 m to more than 5 m before the camera comes back
  for (const char* f : {"configs/features/retreat-polar.json", "configs/features/retreat-sphere.json"}) {
    INFO(f);
    const Run b = run(config::load(test::source_path(f)));
    CHECK(b.r.status == Status::converged);
    // The square is symmetric about the axis: every point's error is the same turn, so
    // the twist is a pure rotation about the axis and the depth never changes.
    double tz_dev = 0, v_other = 0;
    for (std::size_t k = 0; k < b.v.size(); ++k) {
      tz_dev = std::max(tz_dev, std::abs(b.pose[k].translation().z() - 1.0));
      v_other = std::max(v_other, b.v[k].head<5>().cwiseAbs().maxCoeff());
    }
    CHECK(tz_dev < 1e-9);
    CHECK(v_other < 1e-9);
    CHECK(b.pose.back().thetau().norm() < 1e-4);
  }
}

TEST_CASE("pbvs: the measured pose carries the configured noise, the true one does not", "[features]") {
  auto j = base_config();
  j["features"] = {{"type", "pbvs"}, {"pose_translation_sigma", 0.002}, {"pose_rotation_sigma_deg", 0.5}};
  j["control"]["max_iterations"] = 400;
  const Config c = parse(j);
  const Run r = run(c);
  REQUIRE(r.f.size() > 100);
  double st = 0, sr = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < r.f.size(); ++k) {
    const SE3 cdMc = c.cdMo * r.pose[k].inverse();  // the simulation's pose at row k
    st += (r.f[k].head<3>() - cdMc.translation()).squaredNorm();
    sr += (r.f[k].tail<3>() - cdMc.thetau()).squaredNorm();
    n += 3;
  }
  // Per-component standard deviations: 0.002 m and 0.5 deg, to 15% over hundreds of draws.
  CHECK(std::sqrt(st / n) == Approx(0.002).epsilon(0.15));
  CHECK(std::sqrt(sr / n) == Approx(0.5 * M_PI / 180).epsilon(0.15));
}

TEST_CASE("moments and 2 1/2 D run with a depth estimator, not only the true depth", "[features]") {
  for (const char* family : {"moments", "2half", "polar", "sphere"}) {
    INFO(family);
    auto j = base_config();
    j["points"] = {{-0.1, -0.1, 0}, {0.12, -0.1, 0}, {0.15, 0.1, 0}, {-0.1, 0.08, 0}, {0.02, 0.13, 0}};
    j["features"] = {{"type", family}};
    j["estimator"] = {{"type", "ekf"}};
    j["control"]["max_iterations"] = 1500;
    const Run r = run(parse(j));
    CHECK(r.r.status == Status::converged);
    CHECK(r.r.depth_error_pct_max < 1.0);
  }
}

TEST_CASE("the inverse-depth plane of points on a plane, and its fallback", "[features]") {
  // Plane n.X = d with n = (0.2, -0.3, 1) / |.|, d = 1.5: 1/Z = (n_x x + n_y y + n_z) / d.
  const Vec3 n = Vec3(0.2, -0.3, 1).normalized();
  VecX s(10), z(5);
  const double xs[] = {-0.2, 0.1, 0.3, -0.05, 0.15}, ys[] = {0.1, -0.2, 0.25, 0.0, 0.3};
  for (int i = 0; i < 5; ++i) {
    s[2 * i] = xs[i], s[2 * i + 1] = ys[i];
    z[i] = 1.5 / (n.x() * xs[i] + n.y() * ys[i] + n.z());
  }
  const Vec3 p = inverse_depth_plane(s, z);
  CHECK((p - n / 1.5).norm() < 1e-13);
  // Collinear image points: no tilt can be told; the mean inverse depth.
  VecX s2(6), z2(3);
  s2 << 0, 0, 0.1, 0.1, 0.2, 0.2;
  z2 << 1, 2, 4;
  const Vec3 q = inverse_depth_plane(s2, z2);
  CHECK(q[0] == 0);
  CHECK(q[1] == 0);
  CHECK(q[2] == Approx((1 + 0.5 + 0.25) / 3));
}

TEST_CASE("validate names what a family cannot take", "[features]") {
  auto refused = [](const nlohmann::json& j, const std::string& path, const std::string& words) {
    INFO(j.dump());
    try {
      parse(j);
      FAIL("accepted");
    } catch (const config::ConfigError& e) {
      bool found = false;
      for (const auto& item : e.items()) found |= item.path == path && item.message.find(words) != std::string::npos;
      if (!found)
        for (const auto& item : e.items()) UNSCOPED_INFO(item.path << ": " << item.message);
      CHECK(found);
    }
  };
  auto j = base_config();
  j["features"] = {{"type", "pbvs"}};
  j["estimator"] = {{"type", "gpf"}};
  refused(j, "/estimator/type", "takes only estimator \"true\"");
  j = base_config();
  j["features"] = {{"type", "polr"}};
  refused(j, "/features/type", "did you mean \"polar\"");
  j["features"] = {{"type", "2half"}, {"point", 4}};
  refused(j, "/features/point", "one of the 4 points");
  j["features"] = {{"type", "polar"}, {"depth", 1}};
  refused(j, "/features/depth", "unknown key");
  j["features"] = {{"type", "2half"}};
  j["points"] = nlohmann::json::array();
  refused(j, "/points", "at least 1 point");

  // lines and circle bring their own points.
  j = base_config();
  j["features"] = {{"type", "lines"}, {"lines", {{{0, 0, 0}, {0.1, 0, 0}}, {{0, 0, 0}, {0, 0.1, 0}}}}};
  refused(j, "/points", "brings its own points");
  j.erase("points");
  j["features"]["lines"][1][1] = {0, 0, 0};
  refused(j, "/features/lines/1", "two different points");
  j["features"]["lines"] = nlohmann::json::array();
  refused(j, "/features/lines", "non-empty array");
  j["features"] = {{"type", "circle"}, {"circle", {{"center", {0, 0, 0}}, {"normal", {0, 0, 0}}, {"radius", 0.1}}}};
  refused(j, "/features/circle/normal", "non-zero normal");
  j["features"]["circle"]["normal"] = {0, 0, 1};
  j["features"]["contour_points"] = 4;
  refused(j, "/features/contour_points", "");
  j["features"].erase("contour_points");
  j["features"]["circle"].erase("radius");
  refused(j, "/features/circle/radius", "missing");
}

TEST_CASE("lines and a circle: their own points are the measured ones, and any estimator serves", "[features]") {
  auto j = base_config();
  j.erase("points");
  j["estimator"] = {{"type", "ekf"}};
  j["features"] = {{"type", "lines"},
                   {"lines", {{{-0.1, 0.1, 0}, {-0.1, -0.1, 0}}, {{-0.1, -0.1, 0}, {0.1, -0.1, 0}},
                              {{0.1, 0.1, 0}, {0.1, -0.1, 0}}, {{-0.1, 0.1, 0}, {0.1, 0.1, 0}}}}};
  const Config lc = parse(j);
  CHECK(lc.points.cols() == 8);  // two points a line
  CHECK(lc.points.col(2) == Vec3(-0.1, -0.1, 0));
  const Run lr = run(lc);
  CHECK(lr.r.status == Status::converged);
  CHECK(lr.r.depth_error_pct_max < 1.0);

  j["features"] = {{"type", "circle"},
                   {"circle", {{"center", {0.02, 0, 0}}, {"normal", {0, 0, 2}}, {"radius", 0.08}}},
                   {"contour_points", 12}};
  const Config cc = parse(j);
  REQUIRE(cc.points.cols() == 12);
  for (Eigen::Index k = 0; k < 12; ++k) {  // on the circle: in its plane, at its radius from its centre
    CHECK(cc.points(2, k) == Approx(0).margin(1e-15));
    CHECK((cc.points.col(k) - Vec3(0.02, 0, 0)).norm() == Approx(0.08));
  }
  const Run cr = run(cc);
  CHECK(cr.r.status == Status::converged);
  // At the end the ellipse is the goal's: a fronto-parallel circle at 0.9 m, radius 0.08,
  // centre 0.02 m off the axis: xc = 0.02 / 0.9, n20 = n02 = r^2 / (4 Z^2), n11 = 0.
  const VecX& f = cr.f.back();
  CHECK(f[0] == Approx(0.02 / 0.9).margin(1e-4));
  CHECK(f[1] == Approx(0).margin(1e-4));
  CHECK(f[2] == Approx(0.08 * 0.08 / (4 * 0.81)).margin(1e-5));
  CHECK(f[3] == Approx(0).margin(1e-5));
  CHECK(f[4] == Approx(0.08 * 0.08 / (4 * 0.81)).margin(1e-5));
}
