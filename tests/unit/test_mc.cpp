// Monte Carlo engine: per-trial independence, ordering, draws, statistics.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "ibvs/scenario/config.hpp"
#include "ibvs/config/diagnostics.hpp"
#include "ibvs/experiment/planning/draw.hpp"
#include "ibvs/config/points.hpp"
#include "ibvs/experiment/engines/runner.hpp"
#include "ibvs/experiment/records/stats.hpp"
#include "ibvs/geometry/so3.hpp"
#include "ibvs/experiment/records/trials_csv.hpp"

using namespace ibvs;
using nlohmann::json;

namespace {

json base_json() {
  return json::parse(R"({
    "name": "mc-unit",
    "camera": {"fx": 840, "fy": 840, "cx": 320, "cy": 240, "width": 640, "height": 480},
    "points": [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]],
    "initial_pose": {"translation": [0.05, -0.05, 0.9], "thetau_deg": [5, -5, 20]},
    "desired_pose": {"translation": [0, 0, 0.75], "thetau_deg": [0, 0, 0]},
    "control": {"gain": 0.8, "dt": 0.04, "max_iterations": 60, "tolerance": 0.004},
    "estimator": {"type": "noisy", "relative_error": 0.2, "mode": "random"},
    "noise": {"pixel_sigma": 0.5},
    "monte_carlo": {"trials": 12, "initial_translation_sigma": 0.02, "initial_rotation_sigma_deg": 5,
                    "point_sigma": 0.003, "image_margin_px": 5},
    "seed": 42
  })");
}

std::string row_text(const experiment::TrialRow& r) {
  io::CsvRow row;
  experiment::format_trial_row(r, row);
  return row.end();
}

/// An estimator that throws at iteration 3 of odd trials. It counts its resets
/// (Trial's constructor calls reset() once per trial): with one thread one
/// estimator sees every trial, in order, so the count is the trial index.
class Throwing final : public DepthEstimator {
 public:
  void reset() override { ++trials_; }
  void estimate(const Frame& f, Rng&, VecX& zhat, VecX& zstd) override {
    if (f.k == 3 && trials_ % 2 == 0) throw std::runtime_error("estimator exploded");  // trials 1, 3, 5 (count 2, 4, 6)
    zhat = f.z_true;
    zstd.setConstant(std::nan(""));
  }

 private:
  int trials_ = 0;
};

}  // namespace

TEST_CASE("a trial's row depends on (config, index) alone, not on order or workspace history", "[mc]") {
  const Config c = config::parse(base_json(), "mc-unit.json");
  experiment::TrialWorker a(c), b(c);
  std::vector<std::string> forward, backward(12);
  for (std::uint64_t k = 0; k < 12; ++k) forward.push_back(row_text(experiment::run_one(c, a, k)));
  for (std::uint64_t k = 12; k-- > 0;) backward[k] = row_text(experiment::run_one(c, b, k));
  CHECK(forward == backward);
  // Different trials differ (their own streams).
  CHECK(forward[0] != forward[1]);
}

TEST_CASE("run_jobs gives the same rows for 1 and 2 threads and for a permuted job list", "[mc]") {
  const Config c = config::parse(base_json(), "mc-unit.json");
  const Config* cells[] = {&c};
  auto collect = [&](const experiment::JobList& jobs, int threads, std::size_t window) {
    std::vector<std::pair<std::uint64_t, std::string>> rows;
    experiment::EngineOptions o;
    o.threads = threads;
    o.window = window;
    std::size_t expect = 0;
    experiment::run_jobs(cells, jobs, o, [&](std::size_t i, const experiment::TrialRow& r) {
      CHECK(i == expect++);  // handed back in list order
      rows.emplace_back(r.trial, row_text(r));
    });
    return rows;
  };
  experiment::JobList in_order;
  in_order.add(0, 0, 12);
  experiment::JobList permuted;  // 8..11, then 0..3, then 4..7
  permuted.add(0, 8, 12);
  permuted.add(0, 0, 4);
  permuted.add(0, 4, 8);

  const auto one = collect(in_order, 1, 0);
  const auto two = collect(in_order, 2, 2);  // a tiny reorder window makes threads wait for each other
  auto perm = collect(permuted, 2, 0);
  REQUIRE(one.size() == 12);
  CHECK(one == two);
  CHECK(perm.front().first == 8);
  std::sort(perm.begin(), perm.end());
  CHECK(one == perm);
}

TEST_CASE("a trial that throws becomes an error row and the others still run", "[mc]") {
  Config c = config::parse(base_json(), "mc-unit.json");
  c.make_estimator = [](const EstimatorSetup&) { return std::make_unique<Throwing>(); };
  const Config* cells[] = {&c};
  experiment::JobList jobs;
  jobs.add(0, 0, 6);
  experiment::EngineOptions o;
  o.threads = 1;
  std::vector<experiment::TrialRow> rows;
  experiment::run_jobs(cells, jobs, o, [&](std::size_t, const experiment::TrialRow& r) { rows.push_back(r); });
  REQUIRE(rows.size() == 6);
  for (const auto& r : rows) {
    INFO("trial " << r.trial << ": " << experiment::to_string(r.outcome) << " " << r.reason);
    if (r.trial % 2 == 1) {
      CHECK(r.outcome == experiment::Outcome::error);
      CHECK(r.reason == "estimator exploded");
      CHECK(row_text(r).find(",error,") != std::string::npos);
    } else {
      // Gain 0.8 at dt 0.04 shrinks the error by about 3 % per iteration: 60 are not enough to converge.
      CHECK(r.outcome == experiment::Outcome::max_iterations);
      CHECK(r.iterations == 60);
    }
  }
}

TEST_CASE("JobList maps positions to (cell, trial) across ranges", "[mc]") {
  experiment::JobList j;
  j.add(0, 5, 8);
  j.add(2, 0, 2);
  j.add(1, 3, 3);  // empty: ignored
  j.add(1, 10, 11);
  REQUIRE(j.size() == 6);
  const std::pair<std::uint32_t, std::uint64_t> want[] = {{0, 5}, {0, 6}, {0, 7}, {2, 0}, {2, 1}, {1, 10}};
  for (std::size_t i = 0; i < 6; ++i) {
    CHECK(j.at(i).cell == want[i].first);
    CHECK(j.at(i).trial == want[i].second);
  }
}

TEST_CASE("ReorderBuffer releases items in order whatever order they arrive in", "[mc]") {
  experiment::ReorderBuffer<int> buf;
  std::vector<std::size_t> out;
  for (std::size_t i : {3u, 1u, 0u, 2u, 6u, 4u, 5u}) {
    buf.put(i, static_cast<int>(10 * i), [&](std::size_t k, int v) {
      CHECK(v == static_cast<int>(10 * k));
      out.push_back(k);
    });
  }
  CHECK(out == std::vector<std::size_t>{0, 1, 2, 3, 4, 5, 6});
  CHECK(buf.pending() == 0);
}

TEST_CASE("quantile and the Wilson interval match closed forms", "[mc]") {
  CHECK(std::isnan(experiment::quantile(std::vector<double>{}, 0.5)));
  CHECK(experiment::quantile({7}, 0.9) == 7);
  CHECK(experiment::quantile({4, 1, 3, 2}, 0.5) == Approx(2.5));
  CHECK(experiment::quantile({4, 1, 3, 2}, 0.9) == Approx(3.7));  // pos 2.7 between 3 and 4
  const double z2 = 1.959963984540054 * 1.959963984540054;
  // k = 0: [0, z^2 / (n + z^2)]; k = n: [n / (n + z^2), 1].
  auto [lo0, hi0] = experiment::wilson_interval(0, 10);
  CHECK(lo0 == Approx(0).margin(1e-15));
  CHECK(hi0 == Approx(z2 / (10 + z2)));
  auto [lon, hin] = experiment::wilson_interval(10, 10);
  CHECK(lon == Approx(10 / (10 + z2)));
  CHECK(hin == Approx(1));
  // Symmetric about 1/2 for k = n/2.
  auto [lo, hi] = experiment::wilson_interval(50, 100);
  CHECK(lo + hi == Approx(1));
  CHECK(hi - lo == Approx(2 * 1.959963984540054 * std::sqrt(0.25 / 100 + z2 / 40000) / (1 + z2 / 100)));
}

TEST_CASE("perturbation draws have the configured spread and redraws are counted", "[mc]") {
  json j = base_json();
  j["monte_carlo"] = {{"trials", 1}, {"initial_translation_sigma", 0.01}, {"initial_rotation_sigma_deg", 2}};
  const Config c = config::parse(j, "mc-unit.json");
  const int n = 4000;
  double s2t = 0, s2r = 0, mean_t = 0;
  for (int k = 0; k < n; ++k) {
    const auto d = experiment::draw_trial_setup(c, static_cast<std::uint64_t>(k));
    REQUIRE(d.ok);
    const Vec3 dt = d.setup.cMo.translation() - c.cMo.translation();
    const Vec3 dr = so3::log(d.setup.cMo.rotation() * c.cMo.rotation().transpose());
    mean_t += dt.x() / n;
    s2t += dt.squaredNorm() / (3.0 * n);
    s2r += dr.squaredNorm() / (3.0 * n);
    CHECK(d.setup.cdMo.translation() == c.cdMo.translation());  // no desired sigma: untouched
  }
  // Sample standard deviations within ~4 standard errors of the configured sigmas.
  CHECK(std::sqrt(s2t) == Approx(0.01).epsilon(0.03));
  CHECK(std::sqrt(s2r) == Approx(2 * M_PI / 180).epsilon(0.03));
  CHECK(std::abs(mean_t) < 4 * 0.01 / std::sqrt(n));

  // The same k redraws the same setup.
  const auto a = experiment::draw_trial_setup(c, 17), b = experiment::draw_trial_setup(c, 17);
  CHECK(a.setup.cMo.matrix() == b.setup.cMo.matrix());

  // Large perturbations: some starts are impossible, redrawn, and counted.
  j["monte_carlo"] = {{"trials", 1}, {"initial_translation_sigma", 0.2}, {"max_redraws", 100000}};
  const Config wide = config::parse(j, "mc-unit.json");
  int redraws = 0;
  for (std::uint64_t k = 0; k < 50; ++k) {
    const auto d = experiment::draw_trial_setup(wide, k);
    REQUIRE(d.ok);
    CHECK(experiment::possible_start(wide, d.setup.points, d.setup.cMo, 0, nullptr));
    redraws += d.redraws;
  }
  CHECK(redraws > 0);

  // An impossible margin: given up after max_redraws redraws, with the reason.
  j["monte_carlo"] = {{"trials", 1}, {"image_margin_px", 400}, {"max_redraws", 7}};
  const Config never = config::parse(j, "mc-unit.json");
  const auto d = experiment::draw_trial_setup(never, 3);
  CHECK_FALSE(d.ok);
  CHECK(d.redraws == 7);
  CHECK_THAT(d.reason, Catch::Contains("no possible start in 8 draws"));
  experiment::TrialWorker w(never);
  const auto row = experiment::run_one(never, w, 3);
  CHECK(row.outcome == experiment::Outcome::error);
  CHECK(row.rows == 0);
}

TEST_CASE("the perturbation stream is not the in-trial stream", "[mc]") {
  // (seed, k) and (seed, k | 2^63) are different PCG streams.
  Rng in_trial(42, 5), start(42, experiment::perturbation_stream(5));
  int same = 0;
  for (int i = 0; i < 64; ++i) same += in_trial.bits() == start.bits();
  CHECK(same == 0);
  CHECK(experiment::perturbation_stream(5) != 5);
  CHECK(experiment::perturbation_stream(experiment::kMaxTrialIndex) != experiment::kNominalStream);
}

TEST_CASE("point generators: grid closed form, cloud inside its box", "[mc]") {
  const Points3 g = experiment::grid_points(2, 3, 0.1, Vec3(1, 2, 3));
  REQUIRE(g.cols() == 6);
  CHECK(g.col(0).isApprox(Vec3(0.9, 1.95, 3)));
  CHECK(g.col(2).isApprox(Vec3(1.1, 1.95, 3)));
  CHECK(g.col(5).isApprox(Vec3(1.1, 2.05, 3)));
  CHECK(g.rowwise().mean().isApprox(Vec3(1, 2, 3)));

  Rng rng(1, 2);
  Points3 c(3, 500);
  experiment::cloud_points(Vec3(0.2, 0.4, 0), Vec3(0, 0, 0.5), rng, c);
  CHECK(c.row(0).maxCoeff() <= 0.1);
  CHECK(c.row(0).minCoeff() >= -0.1);
  CHECK(c.row(1).maxCoeff() <= 0.2);
  CHECK(c.row(1).maxCoeff() > 0.15);  // fills the box
  CHECK((c.row(2).array() == 0.5).all());

  json j = base_json();
  j["points"] = {{"generator", "grid"}, {"rows", 3}, {"cols", 3}, {"spacing", 0.05}};
  CHECK(config::parse(j, "g.json").points.cols() == 9);
  j["points"] = {{"generator", "cloud"}, {"count", 6}, {"size", {0.2, 0.2, 0.05}}};
  const Config cc = config::parse(j, "c.json");
  CHECK(cc.points.cols() == 6);
  // A resampled cloud differs between trials; each is a function of k alone.
  const auto s1 = experiment::draw_trial_setup(cc, 1), s2 = experiment::draw_trial_setup(cc, 2);
  CHECK(s1.setup.points != s2.setup.points);
  CHECK(experiment::draw_trial_setup(cc, 1).setup.points == s1.setup.points);
}

TEST_CASE("monte_carlo, sweep and generator blocks report bad keys with their paths", "[mc][sweep]") {
  auto problems = [](const json& j) {
    try {
      config::parse(j, "bad.json");
    } catch (const config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  json j = base_json();
  j["monte_carlo"]["point_sigm"] = 0.1;
  j["monte_carlo"]["trials"] = 0;
  std::string p = problems(j);
  CHECK_THAT(p, Catch::Contains("bad.json: /monte_carlo/point_sigm: unknown key (did you mean \"point_sigma\"?)"));
  CHECK_THAT(p, Catch::Contains("/monte_carlo/trials: must be in [1, 1000000000]"));

  j = base_json();
  j["points"] = {{"generator", "grd"}};
  CHECK_THAT(problems(j), Catch::Contains("/points/generator: expected one of \"grid\", \"cloud\", found \"grd\" (did you mean \"grid\"?)"));
  j["points"] = {{"generator", "grid"}, {"rows", 1}, {"cols", 2}, {"spacing", 0.1}};
  CHECK_THAT(problems(j), Catch::Contains("a grid needs at least 3 points"));

  j = base_json();
  j["sweep"] = {{"vary", {{{"key", "noise.pixel_sigma"}, {"values", json::array()}}}}};
  CHECK_THAT(problems(j), Catch::Contains("/sweep/vary/0/values: expected a non-empty array"));
  j["sweep"] = {{"vary", {{{"key", "seed"}, {"values", {1, 2}}}, {{"key", "seed"}, {"values", {3}}}}}};
  CHECK_THAT(problems(j), Catch::Contains("/sweep/vary/1/key: \"seed\" is varied twice"));
  j["sweep"] = {{"varry", 1}};
  p = problems(j);
  CHECK_THAT(p, Catch::Contains("/sweep/varry: unknown key (did you mean \"vary\"?)"));
  CHECK_THAT(p, Catch::Contains("/sweep/vary: missing required key"));
}
