// Time in the loop: a controller delayed by d frames sees the image measured
// d rows earlier; a command delayed by d frames moves the camera with the
// twist computed d rows earlier; zero delays give today's bytes.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "ibvs/experiment/planning/draw.hpp"
#include "ibvs/scenario/config.hpp"
#include "ibvs/sim/trial.hpp"
#include "support/scene.hpp"
#include "support/trace_rows.hpp"

using namespace ibvs;

namespace {
nlohmann::json base() { return test::four_point_scene(); }
test::States run(const Config& c, TrialResult* r = nullptr) { return test::run_states(c, r); }
using test::States;
/// The formatted trace rows of the trial of c with setup s.
std::vector<std::vector<std::string>> rows(const Config& c, const TrialSetup& s) {
  test::TraceRows t;
  Workspace ws(c);
  run_trial(c, ws, s, &t);
  return t.rows;
}
}  // namespace

TEST_CASE("measurement delay: the controller sees the image measured d rows earlier", "[delay]") {
  for (const int d : {1, 3, 7}) {
    INFO("delay " << d);
    auto j = base();
    j["control"]["measurement_delay"] = d;
    j["noise"] = {{"pixel_sigma", 0.5}};
    j["estimator"] = {{"type", "ekf"}};
    j["control"]["tolerance"] = 2e-3;  // above the noise
    const Config c = config::parse(j, "test.json");
    TrialResult r;
    const States st = run(c, &r);
    CHECK(r.status == Status::converged);
    REQUIRE(st.v.size() > static_cast<std::size_t>(d) + 10);
    for (int k = 0; k < d; ++k) {  // no image yet: the camera holds still
      CHECK(st.v[k] == Twist::Zero());
      CHECK(st.pose[k + 1].translation() == st.pose[0].translation());
    }
    for (std::size_t k = d; k < st.v.size(); ++k) {
      const VecX& uv = st.uv[k - d];  // the pixels measured then
      for (Eigen::Index i = 0; 2 * i < uv.size(); ++i) {
        CHECK(st.s[k][2 * i] == Approx((uv[2 * i] - 320) / 800).epsilon(1e-15));
        CHECK(st.s[k][2 * i + 1] == Approx((uv[2 * i + 1] - 240) / 800).epsilon(1e-15));
      }
    }
  }
}

TEST_CASE("measurement delay: the first twist is the undelayed one, d rows later", "[delay]") {
  auto j = base();
  const States plain = run(config::parse(j, "test.json"));
  j["control"]["measurement_delay"] = 4;
  const States late = run(config::parse(j, "test.json"));
  // Nothing moved for 4 rows and there is no noise: the image seen at row 4 is row 0's.
  CHECK(late.v[4] == plain.v[0]);
  CHECK(late.v[5] != plain.v[1]);  // from then on the loops differ
}

TEST_CASE("command delay: the camera moves with the twist computed d rows earlier", "[delay]") {
  for (const int d : {1, 4}) {
    INFO("delay " << d);
    auto j = base();
    j["control"]["command_delay"] = d;
    const Config c = config::parse(j, "test.json");
    TrialResult r;
    const States st = run(c, &r);
    CHECK(r.status == Status::converged);
    for (std::size_t k = 0; k + 1 < st.pose.size(); ++k) {
      const Twist executed = k >= static_cast<std::size_t>(d) ? st.v[k - d] : Twist::Zero();
      const SE3 expected = SE3::exp(executed * c.control.dt).inverse() * st.pose[k];
      CHECK((st.pose[k + 1].translation() - expected.translation()).norm() < 1e-15);
      CHECK((st.pose[k + 1].rotation() - expected.rotation()).norm() < 1e-15);
    }
  }
}

TEST_CASE("zero delays give the bytes of a config without them", "[delay]") {
  auto rows = [](const nlohmann::json& j) {
    const Config c = config::parse(j, "test.json");
    test::TraceRows t;
    Workspace ws(c);
    const TrialSetup setup = TrialSetup::nominal(c);
    run_trial(c, ws, setup, &t);
    return t.rows;
  };
  auto j = base();
  j["noise"] = {{"pixel_sigma", 0.4}};
  j["estimator"] = {{"type", "gpf"}};
  const auto plain = rows(j);
  j["control"]["measurement_delay"] = 0;
  j["control"]["command_delay"] = 0;
  CHECK(rows(j) == plain);
}

TEST_CASE("Monte Carlo draws of the delays and the quantization: uniform on their ranges, each trial as if fixed",
          "[delay][mc]") {
  auto j = base();
  j["monte_carlo"] = {{"initial_translation_sigma", 0.01}};
  j["noise"] = {{"pixel_sigma", 0.3}};
  const Config plain = config::parse(j, "test.json");
  j["control"]["measurement_delay"] = 1;
  j["monte_carlo"]["measurement_delay_max"] = 3;
  j["monte_carlo"]["command_delay_max"] = 2;
  j["noise"]["quantization_px"] = 0.5;
  j["monte_carlo"]["quantization_px_max"] = 2.0;
  const Config drawn = config::parse(j, "test.json");
  std::vector<int> md(4, 0), cd(3, 0);
  double q_sum = 0;
  const int n = 3000;
  for (int k = 0; k < n; ++k) {
    const TrialSetup a = experiment::trial_setup(plain, k), b = experiment::trial_setup(drawn, k);
    REQUIRE(a.cMo.translation() == b.cMo.translation());  // common random numbers: the starts are the same
    REQUIRE(b.measurement_delay >= 1);
    REQUIRE(b.measurement_delay <= 3);
    REQUIRE(b.command_delay >= 0);
    REQUIRE(b.command_delay <= 2);
    REQUIRE(b.quantization_px >= 0.5);
    REQUIRE(b.quantization_px <= 2.0);
    ++md[b.measurement_delay], ++cd[b.command_delay], q_sum += b.quantization_px;
  }
  // Uniform: each of the 3 values about n / 3 (5 sigma of a binomial is about 130).
  for (int d = 1; d <= 3; ++d) CHECK(std::abs(md[d] - n / 3) < 130);
  for (int d = 0; d <= 2; ++d) CHECK(std::abs(cd[d] - n / 3) < 130);
  CHECK(q_sum / n == Approx(1.25).epsilon(0.02));

  // A trial with drawn values runs as the config with those values fixed.
  const std::uint64_t k = 7;
  const TrialSetup b = experiment::trial_setup(drawn, k);
  auto fixed = j;
  fixed["control"]["measurement_delay"] = b.measurement_delay;
  fixed["control"]["command_delay"] = b.command_delay;
  fixed["noise"]["quantization_px"] = b.quantization_px;
  fixed["monte_carlo"].erase("measurement_delay_max");
  fixed["monte_carlo"].erase("command_delay_max");
  fixed["monte_carlo"].erase("quantization_px_max");
  const Config cf = config::parse(fixed, "test.json");
  const TrialSetup f = experiment::trial_setup(cf, k);
  REQUIRE(f.cMo.translation() == b.cMo.translation());
  CHECK(rows(drawn, b) == rows(cf, f));
}

TEST_CASE("Monte Carlo draws of the loss rate and the lens: distributed as stated, each trial as if fixed",
          "[occlusion][distortion][mc]") {
  auto j = base();
  j["monte_carlo"] = {{"initial_translation_sigma", 0.01}};
  j["noise"] = {{"pixel_sigma", 0.3}};
  j["camera"]["kud"] = 0.05;
  j["occlusion"] = {{"loss_probability", 0.02}};
  const Config plain = config::parse(j, "test.json");
  j["monte_carlo"]["loss_probability_max"] = 0.1;
  j["monte_carlo"]["kud_sigma"] = 0.02;
  const Config drawn = config::parse(j, "test.json");
  const int n = 3000;
  double p_sum = 0, k_sum = 0, k_sq = 0;
  for (int k = 0; k < n; ++k) {
    const TrialSetup a = experiment::trial_setup(plain, k), b = experiment::trial_setup(drawn, k);
    REQUIRE(a.cMo.translation() == b.cMo.translation());  // drawn after the start: the starts are the same
    REQUIRE(a.loss_probability == 0.02);
    REQUIRE(a.kud == 0.05);
    REQUIRE(b.loss_probability >= 0.02);
    REQUIRE(b.loss_probability <= 0.1);
    p_sum += b.loss_probability, k_sum += b.kud, k_sq += b.kud * b.kud;
  }
  // Uniform on [0.02, 0.1]: mean 0.06 (its standard error over n is 4e-4); kud ~ N(0.05, 0.02^2).
  CHECK(p_sum / n == Approx(0.06).margin(0.002));
  const double mean = k_sum / n, sd = std::sqrt(k_sq / n - mean * mean);
  CHECK(mean == Approx(0.05).margin(0.002));
  CHECK(sd == Approx(0.02).epsilon(0.06));

  const std::uint64_t k = 11;
  const TrialSetup b = experiment::trial_setup(drawn, k);
  auto fixed = j;
  fixed["occlusion"]["loss_probability"] = b.loss_probability;
  fixed["camera"]["kud"] = b.kud;
  fixed["monte_carlo"].erase("loss_probability_max");
  fixed["monte_carlo"].erase("kud_sigma");
  const Config cf = config::parse(fixed, "test.json");
  const TrialSetup f = experiment::trial_setup(cf, k);
  REQUIRE(f.cMo.translation() == b.cMo.translation());
  const auto drawn_rows = rows(drawn, b);
  CHECK(drawn_rows == rows(cf, f));
  CHECK_FALSE(drawn_rows == rows(plain, experiment::trial_setup(plain, k)));  // the draw does act
}

TEST_CASE("a drawn loss rate needs Cartesian points and a maximum above the fixed rate", "[occlusion][mc]") {
  auto j = base();
  j["occlusion"] = {{"loss_probability", 0.2}};
  j["monte_carlo"] = {{"loss_probability_max", 0.1}};
  CHECK_THROWS_WITH(config::parse(j, "bad.json"), Catch::Contains("/monte_carlo/loss_probability_max") &&
                                                      Catch::Contains("occlusion.loss_probability = 0.2"));
}

TEST_CASE("a drawn range below its fixed value is a config error naming the key", "[delay][mc]") {
  auto j = base();
  j["control"]["measurement_delay"] = 4;
  j["monte_carlo"] = {{"measurement_delay_max", 2}};
  try {
    (void)config::parse(j, "bad.json");
    FAIL("accepted measurement_delay_max below control.measurement_delay");
  } catch (const std::exception& e) {
    const std::string m = e.what();
    CHECK(m.find("/monte_carlo/measurement_delay_max") != std::string::npos);
    CHECK(m.find("control.measurement_delay = 4") != std::string::npos);
  }
}
