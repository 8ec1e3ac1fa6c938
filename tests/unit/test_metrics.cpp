// The per-trial metrics that compare depth estimators: settle iterations,
// NEES and the error without pixel noise. Expected values come from hand-made
// sequences and, for real runs, are recomputed here from each trial's trace.
#include <cmath>
#include <optional>

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include "ibvs/experiment/engines/runner.hpp"
#include "ibvs/geometry/se3.hpp"
#include "support/cli.hpp"

using namespace ibvs;
using namespace ibvs::test;
using experiment::DepthMetrics;

namespace {

VecX vec(std::initializer_list<double> v) {
  VecX x(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double d : v) x[i++] = d;
  return x;
}

/// Feeds mean errors only (one point whose depth error is that mean, no zstd).
DepthMetrics from_errors(std::initializer_list<double> errors) {
  DepthMetrics m;
  int k = 0;
  const VecX none = vec({std::nan("")});
  for (double e : errors) {
    m.add(k++, e, vec({1 + e / 100}), vec({1}), none);
  }
  return m;
}

}  // namespace

TEST_CASE("metrics: settle is the first iteration after the last one at or above the threshold", "[metrics]") {
  // k:                    0   1  2  3    4  5    6
  const auto m = from_errors({10, 6, 4, 0.5, 2, 0.8, 0.3});
  CHECK(m.settle(5.0) == std::optional<int>(2));  // k = 1 was the last >= 5
  CHECK(m.settle(1.0) == std::optional<int>(5));  // k = 4 was the last >= 1
  CHECK(std::isnan(m.nees_mean()));               // no zstd: no NEES
}

TEST_CASE("metrics: never below at the end gives no settle, always below gives 0", "[metrics]") {
  CHECK_FALSE(from_errors({0.5, 0.5, 3}).settle(1.0).has_value());
  CHECK(from_errors({0.5, 0.5, 3}).settle(5.0) == std::optional<int>(0));
  CHECK_FALSE(from_errors({}).settle(5.0).has_value());
  // Exactly at the threshold is not below it.
  CHECK_FALSE(from_errors({0.2, 1.0}).settle(1.0).has_value());
  CHECK_FALSE(from_errors({0.2, std::nan("")}).settle(5.0).has_value());
}

TEST_CASE("metrics: NEES averages ((zhat - z) / zstd)^2 over rows and points with a zstd", "[metrics]") {
  DepthMetrics m;
  // Row 0: point 0 is 2 sigma off (4), point 1 has no zstd. Row 1: 1 sigma (1) and 3 sigma (9).
  m.add(0, 0, vec({1.2, 5}), vec({1.0, 4}), vec({0.1, std::nan("")}));
  m.add(1, 0, vec({0.9, 4.3}), vec({1.0, 4}), vec({0.1, 0.1}));
  CHECK(m.nees_mean() == Approx((4.0 + 1.0 + 9.0) / 3));
  m.reset();
  CHECK(std::isnan(m.nees_mean()));
  CHECK_FALSE(m.settle(1.0).has_value());
}

namespace {

using Table = std::vector<std::vector<std::string>>;

std::size_t col(const Table& t, const std::string& name) {
  for (std::size_t i = 0; i < t[0].size(); ++i)
    if (t[0][i] == name) return i;
  FAIL("no column " << name);
  return 0;
}

double num(const std::string& s) { return s.empty() ? std::nan("") : std::stod(s); }

// A four-point scene with an ekf that starts 40 % off: its depth error falls
// through 5 % and 1 % within the run, and it reports zstd.
const char* kConfig = R"({
  "name": "metrics",
  "camera": {"fx": 800, "fy": 800, "cx": 320, "cy": 240, "width": 640, "height": 480},
  "points": [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]],
  "initial_pose": {"translation": [0.1, -0.05, 1.2], "thetau_deg": [5, -10, 30]},
  "desired_pose": {"translation": [0, 0, 0.6], "thetau_deg": [0, 0, 0]},
  "control": {"gain": 1.0, "dt": 0.04, "max_iterations": 150, "tolerance": 1e-9},
  "estimator": {"type": "ekf", "prior_depth": 0.7, "prior_depth_sigma": 0.3},
  "noise": {"pixel_sigma": 0.5},
  "monte_carlo": {"trials": 3},
  "seed": 11
})";

}  // namespace

TEST_CASE("metrics: trials.csv columns equal what each trial's own trace gives", "[metrics][mc]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kConfig);
  const RunResult r = run_ibvs("mc " + q(cfg) + " -q --traces --out " + q(d / "o"));
  REQUIRE(r.status == 0);
  const Table trials = parse_csv(read_file(d / "o/trials.csv"));
  REQUIRE(trials.size() == 4);

  // The scene, to project the true points independently of the trace's u, v (which carry noise).
  const Mat3 K = (Mat3() << 800, 0, 320, 0, 800, 240, 0, 0, 1).finished();
  const double P[4][2] = {{-0.1, -0.1}, {0.1, -0.1}, {0.1, 0.1}, {-0.1, 0.1}};
  auto pixel = [&](const SE3& cMo, int i) {
    const Vec3 X = cMo.act(Vec3(P[i][0], P[i][1], 0));
    const Vec3 p = K * (X / X.z());
    return Vec2(p.x(), p.y());
  };
  const SE3 cdMo(Mat3::Identity(), Vec3(0, 0, 0.6));

  int settled_1pct = 0;
  for (int k = 0; k < 3; ++k) {
    const Table t = parse_csv(read_file(d / "o/traces" / ("trial_0000" + std::to_string(k) + ".csv")));
    REQUIRE(t.size() > 20);
    // Recompute every metric from the trace rows.
    int last_above5 = -1, last_above1 = -1;
    double last = 0, nees = 0, true_px = 0;
    int nees_n = 0;
    for (std::size_t row = 1; row < t.size(); ++row) {
      double mean = 0;
      for (int i = 0; i < 4; ++i) {
        const double z = num(t[row][col(t, "z_" + std::to_string(i))]);
        const double zh = num(t[row][col(t, "zhat_" + std::to_string(i))]);
        const double sd = num(t[row][col(t, "zstd_" + std::to_string(i))]);
        mean += 100 * std::abs(zh - z) / z / 4;
        nees += std::pow((zh - z) / sd, 2), ++nees_n;
      }
      const int it = static_cast<int>(row) - 1;
      if (mean >= 5) last_above5 = it;
      if (mean >= 1) last_above1 = it;
      last = mean;
      // The error without noise, from the pose: cMo from (t, theta u) of the row.
      const Vec3 tr(num(t[row][col(t, "tx")]), num(t[row][col(t, "ty")]), num(t[row][col(t, "tz")]));
      const Vec3 tu(num(t[row][col(t, "tux")]), num(t[row][col(t, "tuy")]), num(t[row][col(t, "tuz")]));
      const Mat3 R = tu.norm() > 0 ? Mat3(Eigen::AngleAxisd(tu.norm(), tu.normalized())) : Mat3::Identity();
      const SE3 cMo(R, tr);
      double e2 = 0;
      for (int i = 0; i < 4; ++i) e2 += (pixel(cMo, i) - pixel(cdMo, i)).squaredNorm();
      true_px = std::sqrt(e2);
      CHECK(num(t[row][col(t, "true_error_norm_px")]) == Approx(true_px).epsilon(1e-6));
    }
    const auto& tr = trials[static_cast<std::size_t>(k) + 1];
    const std::string s5 = tr[col(trials, "depth_settle_5pct")], s1 = tr[col(trials, "depth_settle_1pct")];
    CHECK(s5 == (last < 5 ? std::to_string(last_above5 + 1) : ""));
    CHECK(s1 == (last < 1 ? std::to_string(last_above1 + 1) : ""));
    settled_1pct += !s1.empty();
    CHECK(num(tr[col(trials, "nees_mean")]) == Approx(nees / nees_n).epsilon(1e-9));
    CHECK(num(tr[col(trials, "final_true_error_norm_px")]) == Approx(true_px).epsilon(1e-6));
    // With 0.5 px noise the measured error stays near the noise; the true one is far below it.
    CHECK(num(tr[col(trials, "final_error_norm_px")]) > true_px);
  }
  CHECK(settled_1pct > 0);  // the scene does exercise the settle column

  // summary.json counts the settled trials.
  const std::string summary = read_file(d / "o/summary.json");
  CHECK_THAT(summary, Catch::Contains("\"depth_settle_1pct\"") && Catch::Contains("\"nees_mean\""));
}

TEST_CASE("metrics: without pixel noise the true error is the measured error", "[metrics]") {
  TempDir d;
  std::string c = kConfig;
  c.replace(c.find("\"pixel_sigma\": 0.5"), 18, "\"pixel_sigma\": 0.0");
  const std::string cfg = d.write("c.json", c);
  REQUIRE(run_ibvs("run " + q(cfg) + " -q --out " + q(d / "r")).status == 0);
  const Table t = parse_csv(read_file(d / "r/trace.csv"));
  REQUIRE(t.size() > 10);
  for (std::size_t row = 1; row < t.size(); ++row)
    CHECK(num(t[row][col(t, "true_error_norm_px")]) == Approx(num(t[row][col(t, "error_norm_px")])).epsilon(1e-12));
}
