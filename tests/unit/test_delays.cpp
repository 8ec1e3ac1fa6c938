// Time in the loop: a controller delayed by d frames sees the image measured
// d rows earlier; a command delayed by d frames moves the camera with the
// twist computed d rows earlier; zero delays give today's bytes.
#include <catch2/catch.hpp>

#include <vector>

#include "ibvs/scenario/config.hpp"
#include "ibvs/sim/trial.hpp"
#include "support/scene.hpp"
#include "support/trace_rows.hpp"

using namespace ibvs;

namespace {
nlohmann::json base() { return test::four_point_scene(); }
test::States run(const Config& c, TrialResult* r = nullptr) { return test::run_states(c, r); }
using test::States;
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
