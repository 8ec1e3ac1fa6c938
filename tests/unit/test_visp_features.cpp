// Every row of ibvs's trace against the traces ViSP 3.5.0 produced for each
// feature family (tests/data/visp/features/README.md): the twist, the pose
// and the features, to 1e-9, on ViSP's example scene and on a scene nobody
// tuned on; the same number of rows (the loop stops at the same iteration).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "ibvs/io/trace_writer.hpp"
#include "ibvs/scenario/config.hpp"
#include "ibvs/sim/trial.hpp"
#include "support/cli.hpp"
#include "support/trace_rows.hpp"

using namespace ibvs;

namespace {

/// Column index by name in a header row.
std::map<std::string, std::size_t> index_of(const std::vector<std::string>& header) {
  std::map<std::string, std::size_t> m;
  for (std::size_t j = 0; j < header.size(); ++j) m[header[j]] = j;
  return m;
}

void compare_with_visp(const std::string& name) {
  INFO(name);
  const Config c = config::load(test::data_path("visp/features/" + name + ".json"));
  const auto ref = test::parse_csv(test::read_file(test::data_path("visp/features/" + name + ".trace.csv")));
  REQUIRE(ref.size() >= 2);
  Workspace ws(c);
  const TrialSetup setup = TrialSetup::nominal(c);
  test::TraceRows got;
  run_trial(c, ws, setup, &got);
  const auto ours = index_of(io::trace_columns(ws.n, *ws.estimator, ws.features));
  const auto theirs = index_of(ref[0]);
  REQUIRE(got.rows.size() == ref.size() - 1);

  // Pairs (our column, ViSP's column): twist, pose, and each feature row.
  std::vector<std::pair<std::size_t, std::size_t>> cols;
  for (const char* n : {"error_norm", "vx", "vy", "vz", "wx", "wy", "wz", "tx", "ty", "tz", "tux", "tuy", "tuz"})
    cols.emplace_back(ours.at(n), theirs.at(n));
  const Eigen::Index m = ws.features.rows(ws.n);
  for (Eigen::Index j = 0; j < m; ++j)
    cols.emplace_back(ours.at(ws.features.column(j)), theirs.at("s_" + std::to_string(j)));

  std::vector<double> worst(cols.size(), 0.0);
  for (std::size_t k = 0; k < got.rows.size(); ++k)
    for (std::size_t j = 0; j < cols.size(); ++j) {
      const double d = std::abs(std::stod(got.rows[k].at(cols[j].first)) - std::stod(ref[k + 1].at(cols[j].second)));
      worst[j] = std::max(worst[j], std::isnan(d) ? INFINITY : d);
    }
  for (std::size_t j = 0; j < cols.size(); ++j) {
    INFO("column " << ref[0][cols[j].second] << ": max |ours - ViSP| = " << worst[j]);
    CHECK(worst[j] <= 1e-9);
  }
}

}  // namespace

TEST_CASE("ViSP 3.5 polar points (servoSimuFourPoints2DPolarCamVelocityDisplay) and another scene", "[visp][features]") {
  compare_with_visp("polar-example");
  compare_with_visp("polar-other");
}

TEST_CASE("ViSP 3.5 PBVS on cdMc (servoSimu3D_cdMc_CamVelocity) and another scene", "[visp][features]") {
  compare_with_visp("pbvs-example");
  compare_with_visp("pbvs-other");
}

TEST_CASE("ViSP 3.5 2 1/2 D: point, Z, theta-u (servoSimuPoint2DhalfCamVelocity1) and another scene",
          "[visp][features]") {
  compare_with_visp("2half-example");
  compare_with_visp("2half-other");
}

TEST_CASE("ViSP 3.5 image moments of points (servoMomentPoints) and another scene", "[visp][features]") {
  compare_with_visp("moments-example");
  compare_with_visp("moments-other");
}

TEST_CASE("ViSP 3.5 lines (servoSimuSquareLine2DCamVelocityDisplay) and another scene", "[visp][features]") {
  compare_with_visp("lines-example");
  compare_with_visp("lines-other");
}

TEST_CASE("ViSP 3.5 a circle's ellipse (servoSimuCircle2DCamVelocity) and another scene", "[visp][features]") {
  compare_with_visp("circle-example");
  compare_with_visp("circle-other");
}
