// Lost features (/occlusion): the loss chain has the configured rates; the
// controller's twist is the least squares of the seen points, computed here by
// hand; with fewer than 3 seen the camera holds still; every estimator carries
// a hidden point through the known motion alone; no occlusion gives today's bytes.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/SVD>

#include "ibvs/estimation/depth_estimator.hpp"
#include "ibvs/features/interaction.hpp"
#include "ibvs/scenario/config.hpp"
#include "ibvs/sim/trial.hpp"
#include "support/cli.hpp"
#include "support/scene.hpp"
#include "support/trace_rows.hpp"

using namespace ibvs;

namespace {

Config parse(const nlohmann::json& j) { return config::parse(j, "test.json"); }

/// The workspace's estimator, reset, and the buffers of one frame of the four-point
/// scene's estimator tests: features s, true depths z = 1.2 (the filters must not read
/// them) with their sigmas, and the outputs.
struct Bench {
  explicit Bench(const nlohmann::json& j) : c(parse(j)), ws(c), e(*ws.estimator) { e.reset(); }
  Config c;  // the workspace refers to it
  Workspace ws;
  DepthEstimator& e;
  Rng rng{1, 0};
  VecX s = (VecX(8) << 0.1, -0.05, 0.02, 0.08, -0.1, 0.03, 0.05, 0.05).finished();
  VecX z = VecX::Constant(4, 1.2), zs = VecX::Constant(4, 0.9), zhat = VecX(4), zstd = VecX(4);
};

std::vector<std::vector<std::string>> rows(const Config& c) {
  test::TraceRows t;
  Workspace ws(c);
  run_trial(c, ws, TrialSetup::nominal(c), &t);
  return t.rows;
}

/// Per row: the seen flags, the twist, the pose, the pixels and the depths used.
struct Rows final : TraceSink {
  std::vector<std::vector<unsigned char>> seen;
  std::vector<Twist> v;
  std::vector<SE3> pose;
  std::vector<VecX> uv, zhat;
  void row(const Trial& t) override {
    seen.push_back(t.workspace().seen);
    v.push_back(t.velocity());
    pose.push_back(t.cMo());
    uv.push_back(t.workspace().uv);
    zhat.push_back(t.workspace().zhat);
  }
};

Rows run(const Config& c, TrialResult* r = nullptr) {
  Rows st;
  Workspace ws(c);
  const TrialResult res = run_trial(c, ws, TrialSetup::nominal(c), &st);
  if (r) *r = res;
  return st;
}

}  // namespace

TEST_CASE("occlusion: none, or a zero loss rate without a region, gives the bytes of a config without it",
          "[occlusion]") {
  auto j = test::four_point_scene();
  j["noise"] = {{"pixel_sigma", 0.4}};
  j["estimator"] = {{"type", "ekf"}};
  const auto plain = rows(parse(j));
  j["occlusion"] = {{"loss_probability", 0}, {"regain_probability", 0.5}};
  CHECK(rows(parse(j)) == plain);
}

TEST_CASE("occlusion: the loss chain hides each point a fraction p / (p + q) of the frames, in gaps of mean 1 / q",
          "[occlusion]") {
  auto j = test::four_point_scene();
  const double p = 0.1, q = 0.25;
  j["occlusion"] = {{"loss_probability", p}, {"regain_probability", q}};
  j["noise"] = {{"pixel_sigma", 0.5}};
  j["control"]["tolerance"] = 1e-9;  // below the noise: the trial runs to max_iterations
  j["control"]["max_iterations"] = 6000;
  TrialResult r;
  const Rows st = run(parse(j), &r);
  REQUIRE(st.seen.size() == 6001);
  long long hidden = 0, samples = 0, gaps = 0, gap_frames = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    for (std::size_t k = 1; k < st.seen.size(); ++k) {  // frame 0 shows every point
      const bool h = !st.seen[k][i];
      hidden += h, ++samples;
      if (h) ++gap_frames, gaps += st.seen[k - 1][i] != 0;
    }
  }
  CHECK(st.seen[0] == std::vector<unsigned char>(4, 1));
  // Stationary fraction 0.286; the chain's correlation (1 - p - q = 0.65) makes
  // its standard error about 0.006 over these 24,000 samples: 5 sigma is 0.03.
  CHECK(double(hidden) / samples == Approx(p / (p + q)).margin(0.03));
  CHECK(double(gap_frames) / gaps == Approx(1 / q).epsilon(0.08));
  CHECK(r.hidden_point_frames == hidden);
}

TEST_CASE("occlusion: the twist is the least squares of the seen points, and with fewer than 3 the camera holds still",
          "[occlusion]") {
  auto j = test::four_point_scene();
  j["occlusion"] = {{"loss_probability", 0.15}, {"regain_probability", 0.3}};
  j["control"]["max_iterations"] = 400;
  const Config c = parse(j);
  TrialResult r;
  const Rows st = run(c, &r);
  int partial = 0, blind = 0;
  for (std::size_t k = 0; k + 1 < st.v.size(); ++k) {
    std::vector<Eigen::Index> seen;
    for (Eigen::Index i = 0; i < 4; ++i)
      if (st.seen[k][static_cast<std::size_t>(i)]) seen.push_back(i);
      else CHECK(std::isnan(st.uv[k][2 * i]));  // the trace leaves a hidden point's pixels empty
    if (seen.size() < 3) {
      ++blind;
      CHECK(st.v[k] == Twist::Zero());
      CHECK(st.pose[k + 1].translation() == st.pose[k].translation());
      continue;
    }
    if (seen.size() == 4) continue;
    ++partial;
    // By hand: s and e of the seen points from their pixels, L from s and the
    // true depths (estimator "true"), v = -lambda L^+ e by SVD.
    const auto m = static_cast<Eigen::Index>(2 * seen.size());
    MatX L(m, 6);
    VecX e(m);
    for (std::size_t a = 0; a < seen.size(); ++a) {
      const Eigen::Index i = seen[a];
      const Vec2 s((st.uv[k][2 * i] - 320) / 800, (st.uv[k][2 * i + 1] - 240) / 800);
      const Vec3 Xd = c.cdMo.act(c.points.col(i));
      const Vec2 sd(Xd.x() / Xd.z(), Xd.y() / Xd.z());
      const Vec3 X = st.pose[k].act(c.points.col(i));
      L.middleRows(2 * static_cast<Eigen::Index>(a), 2) = interaction_matrix(s.x(), s.y(), X.z());
      e.segment<2>(2 * static_cast<Eigen::Index>(a)) = s - sd;
    }
    const Vec6 v = -c.control.gain * L.jacobiSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(e);
    CHECK((st.v[k] - v).norm() < 1e-10 * (1 + v.norm()));
  }
  CHECK(partial > 20);  // the scene has rows of both kinds
  CHECK(blind > 5);
  CHECK(r.blind_rows == blind);
}

TEST_CASE("occlusion: a hidden point's estimate is carried by the commanded motion alone, for every filter",
          "[occlusion]") {
  // Frame 0 sees the point at (x0, y0) and each estimator starts at its prior
  // Z0; then it is hidden while the camera moves. The carried estimate is the
  // depth of Z0 (x0, y0, 1) moved by the composed motions, whatever was measured.
  for (const char* est : {R"({"type": "ekf", "prior_depth": 1.4})", R"({"type": "gpf", "prior_depth": 1.4})",
                          R"({"type": "observer", "prior_depth": 1.4})", R"({"type": "lsq", "prior_depth": 1.4})"}) {
    INFO(est);
    auto j = test::four_point_scene();
    j["estimator"] = nlohmann::json::parse(est);
    j["occlusion"] = {{"loss_probability", 0.1}};
    Bench b(j);
    DepthEstimator& e = b.e;
    Rng& rng = b.rng;
    auto &s = b.s, &z = b.z, &zs = b.zs, &zhat = b.zhat, &zstd = b.zstd;
    std::vector<unsigned char> seen(4, 1);
    SE3 cMc;
    Twist v = Twist::Zero();
    e.estimate(Frame{0, s, z, zs, cMc, v, seen.data()}, rng, zhat, zstd);
    CHECK(zhat[1] == Approx(1.4));
    Vec3 X = 1.4 * Vec3(s[2], s[3], 1);  // point 1, carried by hand
    seen[1] = 0;
    s.segment<2>(2).setConstant(std::nan(""));
    for (int k = 1; k <= 12; ++k) {
      v << 0.02 * std::sin(k), -0.03, 0.05, 0.04 * std::cos(k), -0.02, 0.1;
      cMc = SE3::exp(v * 0.04).inverse();  // the previous camera frame in this one
      X = cMc.act(X);
      e.estimate(Frame{k, s, z, zs, cMc, v, seen.data()}, rng, zhat, zstd);
      REQUIRE(std::isfinite(zhat[1]));
      CHECK(zhat[1] == Approx(X.z()).epsilon(1e-9));
    }
  }
}

TEST_CASE("occlusion: a region hides the points inside it, and a start inside it is a config error", "[occlusion]") {
  auto j = test::four_point_scene();
  j["occlusion"] = {{"region", {200, 135, 265, 175}}};  // about the goal pixel of point 0, away from the start
  j["control"]["max_iterations"] = 300;
  const Config c = parse(j);
  const Rows st = run(c);
  int hidden = 0;
  for (std::size_t k = 1; k < st.seen.size(); ++k)
    for (Eigen::Index i = 0; i < 4; ++i) {
      const Vec3 X = st.pose[k].act(c.points.col(i));
      const double u = 320 + 800 * X.x() / X.z(), v = 240 + 800 * X.y() / X.z();  // noise-free pixels
      const bool inside = u >= 200 && u <= 265 && v >= 135 && v <= 175;
      CHECK(bool(st.seen[k][static_cast<std::size_t>(i)]) == !inside);
      hidden += inside;
    }
  CHECK(hidden > 0);

  j["occlusion"]["region"] = {0, 0, 640, 400};  // covers the start's points
  try {
    (void)parse(j);
    FAIL("accepted a start inside /occlusion/region");
  } catch (const std::exception& ex) {
    const std::string m = ex.what();
    CHECK(m.find("/initial_pose") != std::string::npos);
    CHECK(m.find("/occlusion/region") != std::string::npos);
  }
  j["occlusion"] = {{"loss_probability", 0.1}};
  j["features"] = {{"type", "polar"}};
  CHECK_THROWS_WITH(parse(j), Catch::Contains("/occlusion") && Catch::Contains("polar"));
}

TEST_CASE("occlusion: an mc's trials.csv ends with the counters, each trial's as its replay's run.json says",
          "[occlusion][cli]") {
  test::TempDir dir;
  auto j = test::four_point_scene();
  j["name"] = "occ";
  j["occlusion"] = {{"loss_probability", 0.08}};
  j["monte_carlo"] = {{"trials", 6}, {"initial_translation_sigma", 0.01}};
  j["control"]["max_iterations"] = 300;
  const std::string cfg = dir.write("occ.json", j.dump());
  REQUIRE(test::run_ibvs("mc " + test::q(cfg) + " -q --out " + test::q(dir / "mc")).status == 0);
  const auto t = test::parse_csv(test::read_file(dir / "mc" / "trials.csv"));
  REQUIRE(t.size() == 7);
  const std::size_t w = t[0].size();
  REQUIRE(t[0][w - 2] == "hidden_point_frames");
  REQUIRE(t[0][w - 1] == "blind_rows");
  for (const int k : {2, 5}) {
    const auto out = dir / ("run" + std::to_string(k));
    REQUIRE(test::run_ibvs("run " + test::q(cfg) + " -q --trial " + std::to_string(k) + " --out " + test::q(out)).status == 0);
    const auto rec = nlohmann::json::parse(test::read_file(out / "run.json"));
    CHECK(t[k + 1][w - 2] == std::to_string(rec["occlusion"]["hidden_point_frames"].get<long long>()));
    CHECK(t[k + 1][w - 1] == std::to_string(rec["occlusion"]["blind_rows"].get<int>()));
    CHECK(rec["occlusion"]["hidden_point_frames"].get<long long>() > 0);
  }
  // Shards merged read the counters back (the reader checks each row reads back
  // to its own text): the merged file is the unsharded one, byte for byte.
  for (const char* k : {"0/2", "1/2"}) {
    const auto s = test::run_ibvs("mc " + test::q(cfg) + " -q --shard " + k + " --out " +
                                  test::q(dir / (std::string("s") + k[0])));
    INFO(s.out);
    REQUIRE(s.status == 0);
  }
  const auto m = test::run_ibvs("merge " + test::q(dir / "s0") + " " + test::q(dir / "s1") + " --out " + test::q(dir / "m"));
  REQUIRE(m.status == 0);
  CHECK(test::read_file(dir / "m" / "trials.csv") == test::read_file(dir / "mc" / "trials.csv"));

  // Without occlusion the columns are not there.
  j.erase("occlusion");
  const std::string plain = dir.write("plain.json", j.dump());
  REQUIRE(test::run_ibvs("mc " + test::q(plain) + " -q --out " + test::q(dir / "plain")).status == 0);
  CHECK(test::read_file(dir / "plain" / "trials.csv").find("hidden_point_frames") == std::string::npos);
}

TEST_CASE("per-point priors: each filter starts each point at its own prior_depth, and the count is checked",
          "[estimator][prior]") {
  const std::vector<double> prior = {0.8, 1.1, 1.6, 2.3};
  for (const char* type : {"ekf", "gpf", "observer", "lsq"}) {
    INFO(type);
    auto j = test::four_point_scene();
    j["estimator"] = {{"type", type}, {"prior_depth", prior}};
    Bench b(j);
    const SE3 cMc;
    const Twist v = Twist::Zero();
    b.e.estimate(Frame{0, b.s, b.z, b.zs, cMc, v}, b.rng, b.zhat, b.zstd);
    for (Eigen::Index i = 0; i < 4; ++i) CHECK(b.zhat[i] == Approx(prior[static_cast<std::size_t>(i)]).epsilon(1e-12));

    // An array of equal values is the number itself, to the byte.
    auto same = test::four_point_scene();
    same["estimator"] = {{"type", type}, {"prior_depth", 1.3}};
    auto arr = same;
    arr["estimator"]["prior_depth"] = {1.3, 1.3, 1.3, 1.3};
    same["noise"] = arr["noise"] = {{"pixel_sigma", 0.3}};
    CHECK(rows(parse(same)) == rows(parse(arr)));

    j["estimator"]["prior_depth"] = {1.0, 2.0};
    CHECK_THROWS_WITH(parse(j), Catch::Contains("/estimator/prior_depth") && Catch::Contains("4 points") &&
                                    Catch::Contains("found 2"));
  }
}
