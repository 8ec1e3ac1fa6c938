// The `lsq` estimator (Corke's least squares, docs/lsq.md): variant "mvtb"
// against the Machine Vision Toolbox's own trace (tests/data/mvtb/README.md),
// the true-depth loop against the toolbox's, the closed forms of the one-step
// estimate, the gate, the clamp, the smoothing in inverse depth, and
// convergence of the robust variant under pixel noise.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "filter_support.hpp"
#include "ibvs/scenario/config.hpp"
#include "ibvs/io/trace_writer.hpp"
#include "ibvs/sim/trial.hpp"
#include "support/cli.hpp"

using namespace ibvs;
using namespace ibvs::test;

namespace {

/// A CSV as named numeric columns (empty cells are NaN; the toolbox's files end lines in CRLF).
struct Table {
  std::map<std::string, std::size_t> col;
  std::vector<std::vector<double>> rows;
  double at(std::size_t r, const std::string& name) const {
    const auto it = col.find(name);
    REQUIRE(it != col.end());
    return rows.at(r).at(it->second);
  }
  bool has(const std::string& name) const { return col.count(name) > 0; }
};

Table to_table(const std::vector<std::vector<std::string>>& cells) {
  Table t;
  REQUIRE(!cells.empty());
  for (std::size_t j = 0; j < cells[0].size(); ++j) {
    std::string name = cells[0][j];
    if (!name.empty() && name.back() == '\r') name.pop_back();
    t.col[name] = j;
  }
  for (std::size_t r = 1; r < cells.size(); ++r) {
    std::vector<double> row;
    for (const auto& c : cells[r]) row.push_back(c.empty() || c == "\r" ? std::nan("") : std::stod(c));
    t.rows.push_back(row);
  }
  return t;
}

struct Rows final : TraceSink {
  io::CsvRow buf;
  std::vector<std::vector<std::string>> cells;
  void row(const Trial& t) override {
    io::format_trace_row(t, buf);
    cells.push_back(parse_csv(buf.text()).at(0));
  }
};

struct Ran {
  Table trace;
  TrialResult r;
};

Ran run(const std::string& config, const std::vector<std::string>& sets) {
  const Config c = config::load(config, sets);
  Workspace ws(c);
  Rows rows;
  rows.cells.push_back(io::trace_columns(ws.n, *ws.estimator));
  Ran out;
  out.r = run_trial(c, ws, TrialSetup::nominal(c), &rows);
  out.trace = to_table(rows.cells);
  return out;
}

/// Every column of the toolbox's trace (README of tests/data/mvtb) against
/// ours: the same rows, each value within tol. Returns the worst difference.
double compare_with_mvtb(const Ran& ours, const std::string& ref_file, double dt, double tol) {
  const Table ref = to_table(parse_csv(read_file(data_path("mvtb/" + ref_file))));
  REQUIRE(ours.trace.rows.size() == ref.rows.size());
  const char* axis[] = {"x", "y", "z"};
  const char* vel[] = {"vx", "vy", "vz", "wx", "wy", "wz"};
  // The toolbox's object is mkgrid(2, 0.5, pose=SE3.Tz(3)): wMo = Tz(3).
  const SE3 wMo(Mat3::Identity(), Vec3(0, 0, 3));
  double worst_all = 0;
  std::map<std::string, double> worst;
  auto check = [&](const std::string& name, double a, double b) {
    const double d = std::abs(a - b);
    worst[name] = std::max(worst[name], std::isnan(d) ? INFINITY : d);
  };
  const int n = 4;
  for (std::size_t k = 0; k < ref.rows.size(); ++k) {
    check("k", ours.trace.at(k, "iteration"), ref.at(k, "k"));
    check("enorm_px", ours.trace.at(k, "error_norm_px"), ref.at(k, "enorm_px"));
    Twist v;
    Vec3 t, tu;
    for (int j = 0; j < 6; ++j) v[j] = ours.trace.at(k, vel[j]);
    for (int j = 0; j < 3; ++j) {
      t[j] = ours.trace.at(k, std::string("t") + axis[j]);
      tu[j] = ours.trace.at(k, std::string("tu") + axis[j]);
      check("c_t" + std::to_string(j), t[j], ref.at(k, "c_t" + std::to_string(j)));
      check("c_tu" + std::to_string(j), tu[j], ref.at(k, "c_tu" + std::to_string(j)));
    }
    // The camera in the world, from our cMo.
    const double th = tu.norm();
    const Mat3 R = th > 0 ? Mat3(Eigen::AngleAxisd(th, tu / th)) : Mat3::Identity();
    const SE3 wMc = wMo * SE3(R, t).inverse();
    const Vec3 wtu = wMc.thetau();
    for (int j = 0; j < 3; ++j) {
      check("w_t" + std::to_string(j), wMc.translation()[j], ref.at(k, "w_t" + std::to_string(j)));
      check("w_tu" + std::to_string(j), wtu[j], ref.at(k, "w_tu" + std::to_string(j)));
    }
    // v_j is the displacement v dt; vh_j what the toolbox records, [t, vex(R - I)] of exp(v dt).
    const SE3 Td = SE3::exp(v * dt);
    const Mat3& Rd = Td.rotation();
    const Vec3 w(0.5 * (Rd(2, 1) - Rd(1, 2)), 0.5 * (Rd(0, 2) - Rd(2, 0)), 0.5 * (Rd(1, 0) - Rd(0, 1)));
    for (int j = 0; j < 6; ++j) {
      check("v" + std::to_string(j), v[j] * dt, ref.at(k, "v" + std::to_string(j)));
      check("vh" + std::to_string(j), j < 3 ? Td.translation()[j] : w[j - 3], ref.at(k, "vh" + std::to_string(j)));
    }
    for (int i = 0; i < n; ++i) {
      const std::string s = std::to_string(i);
      check("u_" + s, ours.trace.at(k, "u_" + s), ref.at(k, "u_" + s));
      check("v_" + s, ours.trace.at(k, "v_" + s), ref.at(k, "v_" + s));
      check("z_" + s, ours.trace.at(k, "z_" + s), ref.at(k, "z_" + s));
      check("zhat_" + s, ours.trace.at(k, "zhat_" + s), ref.at(k, "zhat_" + s));
      if (ref.has("ut_" + s)) {  // the true (noise-free) pixels
        check("ut_" + s, ours.trace.at(k, "u_" + s), ref.at(k, "ut_" + s));
        check("vt_" + s, ours.trace.at(k, "v_" + s), ref.at(k, "vt_" + s));
      }
    }
  }
  for (const auto& [name, d] : worst) {
    INFO(ref_file << ": column " << name << ", max |ours - toolbox| = " << d);
    CHECK(d <= tol);
    worst_all = std::max(worst_all, d);
  }
  return worst_all;
}

const std::string kScene = data_path("mvtb/rvc3.json");

/// One point seen from two frames: X_p in the previous camera frame, then the
/// camera moves by cprevMc (the current frame in the previous one).
struct TwoViews {
  VecX s0{2}, s1{2};
  double Z0 = 0, Z1 = 0;
  SE3 cMc_prev;
};
TwoViews two_views(const Vec3& X_p, const SE3& cprevMc) {
  TwoViews t;
  t.cMc_prev = cprevMc.inverse();
  const Vec3 X_c = t.cMc_prev.act(X_p);
  t.s0 = X_p.head<2>() / X_p.z();
  t.s1 = X_c.head<2>() / X_c.z();
  t.Z0 = X_p.z();
  t.Z1 = X_c.z();
  return t;
}

/// Feeds frame 0 (s0) and frame 1 (s1, with the motion) and returns zhat after frame 1.
double second_estimate(DepthEstimator& est, const TwoViews& tv, VecX* flow = nullptr) {
  VecX zt(1), zs(1), zhat(1), zstd(1);
  zt.setConstant(std::nan(""));
  zs.setConstant(1);
  const SE3 I;
  const Twist v0 = Twist::Zero();
  Rng rng(1, 0);
  est.reset();
  est.estimate(Frame{0, tv.s0, zt, zs, I, v0}, rng, zhat, zstd);
  const Twist v1 = tv.cMc_prev.inverse().log() / 0.04;
  est.estimate(Frame{1, tv.s1, zt, zs, tv.cMc_prev, v1}, rng, zhat, zstd);
  CHECK(std::isnan(zstd[0]));
  if (flow) {
    MatX x(2, 1);
    est.extra_values(x);
    *flow = x.col(0);  // (flow_px, update) of the one point
  }
  return zhat[0];
}

Twist twist(double vx, double vy, double vz, double wx, double wy, double wz) {
  Twist t;
  t << vx, vy, vz, wx, wy, wz;
  return t;
}

}  // namespace

TEST_CASE("lsq mvtb reproduces the toolbox's least-squares run on the RVC scene to 1e-9", "[lsq][mvtb]") {
  const Ran r = run(kScene, {"estimator={\"type\": \"lsq\", \"variant\": \"mvtb\", \"prior_depth\": 6}"});
  CHECK(r.r.status == Status::converged);
  CHECK(r.r.iterations == 77);  // the toolbox's file: rows k = 0..77
  compare_with_mvtb(r, "rvc3-lsq-exp.csv", 0.04, 1e-9);
  // The columns the toolbox does not have: no uncertainty, one flow and flag per point.
  CHECK(std::isnan(r.trace.at(3, "zstd_0")));
  CHECK(std::isnan(r.trace.at(0, "flow_px_0")));
  CHECK(r.trace.at(3, "update_0") == 1);
}

TEST_CASE("the true-depth loop reproduces the toolbox's true-depth run on the RVC scene to 1e-9", "[lsq][mvtb]") {
  const Ran r = run(kScene, {});
  CHECK(r.r.status == Status::converged);
  CHECK(r.r.iterations == 84);  // rows k = 0..84 in the toolbox's file
  compare_with_mvtb(r, "rvc3-true-exp.csv", 0.04, 1e-9);
}

TEST_CASE("lsq robust is exact noise-free: with the true first depth it is the true-depth run", "[lsq]") {
  // eta = 1/Z of the current frame for any rigid motion (docs/lsq.md), and the
  // estimate carried through the motion is exact too, so with the right
  // first depth (6 m) every zhat is the true depth and the loop is the toolbox's.
  const Ran r = run(kScene, {"estimator={\"type\": \"lsq\", \"prior_depth\": 6}"});
  CHECK(r.r.status == Status::converged);
  for (std::size_t k = 0; k < r.trace.rows.size(); ++k)
    for (int i = 0; i < 4; ++i) {
      const std::string s = std::to_string(i);
      INFO("k " << k << " point " << i);
      CHECK(std::abs(r.trace.at(k, "zhat_" + s) - r.trace.at(k, "z_" + s)) <= 1e-9);
    }
  compare_with_mvtb(r, "rvc3-true-exp.csv", 0.04, 1e-9);
}

TEST_CASE("lsq one step, closed forms: which Jacobian gives which depth", "[lsq]") {
  // Pure translation T of the camera: (x1 - x0) Z0 = x1 T_z - T_x (Jacobian at
  // the current feature gives the *previous* depth) and (x1 - x0) Z1 = x0 T_z - T_x
  // (at the previous feature: the current depth).
  const Vec3 X(0.3, -0.2, 2.0);
  const SE3 translate(Mat3::Identity(), Vec3(0.05, 0.02, 0.2));
  const TwoViews tr = two_views(X, translate);
  REQUIRE(std::abs(tr.Z1 - tr.Z0) > 0.1);
  auto mvtb = make({{"type", "lsq"}, {"variant", "mvtb"}, {"smoothing", 0}});
  auto robust = make({{"type", "lsq"}, {"smoothing", 0}, {"gate", 0}});
  CHECK(second_estimate(*mvtb, tr) == Approx(tr.Z0).epsilon(1e-12));
  CHECK(second_estimate(*robust, tr) == Approx(tr.Z1).epsilon(1e-12));

  // With rotation: robust derotates exactly and stays exact; mvtb's first-order
  // rotational flow (vex(R - I) = sin(theta) u at the current feature) is not.
  const SE3 screw = SE3::exp(twist(0.05, 0.02, 0.2, 0.1, -0.2, 0.3));
  const TwoViews sc = two_views(X, screw);
  CHECK(second_estimate(*robust, sc) == Approx(sc.Z1).epsilon(1e-12));
  const double e_mvtb = std::abs(second_estimate(*mvtb, sc) - sc.Z0) / sc.Z0;
  CHECK(e_mvtb > 1e-3);

  // mvtb's smoothing starts from 0: its first estimate is (1 - alpha) / eta.
  auto mvtb08 = make({{"type", "lsq"}, {"variant", "mvtb"}});
  CHECK(second_estimate(*mvtb08, tr) == Approx(0.2 * tr.Z0).epsilon(1e-12));
}

TEST_CASE("lsq robust gate: no update without informative translational flow", "[lsq]") {
  // A point on the optical axis at the prior depth, a sideways step T_x: the
  // expected flow is fx |T_x| / Z. The gate needs gate * sigma (sigma = max(0.5, 0.2) px).
  const double Z = 1.0, fx = 1000;
  const Vec3 X(0, 0, Z);
  for (double Tx : {0.001, 0.0029, 0.0031, 0.01}) {
    INFO("T_x " << Tx);
    const SE3 m(Mat3::Identity(), Vec3(Tx, 0, 0));
    const TwoViews tv = two_views(X, m);
    auto est = make({{"type", "lsq"}, {"prior_depth", 2.0}, {"gate", 3}});
    VecX flow(2);
    const double zhat = second_estimate(*est, tv, &flow);
    const double expected_flow = fx * Tx / 2.0;  // at the prior depth 2 m (the pose keeps Z)
    CHECK(flow[0] == Approx(expected_flow).epsilon(1e-12));
    if (expected_flow >= 3 * 0.5) {
      CHECK(flow[1] == 1);
      CHECK(zhat == Approx(tv.Z1).epsilon(1e-9));  // first informative frame: the measurement itself
    } else {
      CHECK(flow[1] == 0);
      CHECK(zhat == Approx(2.0).epsilon(1e-12));  // the prior, carried through the motion
    }
  }
  // A pure rotation has no translational flow: the prior is carried through it.
  const SE3 rot = SE3::exp(twist(0, 0, 0, 0.05, 0.1, 0));
  const Vec3 Xr(0.1, 0.1, 1.0);
  const TwoViews tv = two_views(Xr, rot);
  auto est = make({{"type", "lsq"}, {"prior_depth", 3.0}, {"gate", 0}});
  VecX flow(2);
  const double zhat = second_estimate(*est, tv, &flow);
  CHECK(flow[1] == 0);
  // The prior point 3 m along the first ray, seen from the rotated frame.
  const Vec3 P = tv.cMc_prev.act(3.0 * Vec3(tv.s0[0], tv.s0[1], 1));
  CHECK(zhat == Approx(P.z()).epsilon(1e-12));
}

TEST_CASE("lsq robust clamps the depth, mvtb does not", "[lsq]") {
  // A feature moving against the translation gives eta < 0; one moving far too much, a depth < min_depth.
  const Vec3 X(0.1, 0.0, 1.0);
  const SE3 m(Mat3::Identity(), Vec3(0.02, 0, 0));
  TwoViews tv = two_views(X, m);
  const double dx = tv.s1[0] - tv.s0[0];
  for (double scale : {-1.0, 100.0}) {
    INFO("flow times " << scale);
    TwoViews bad = tv;
    bad.s1[0] = tv.s0[0] + scale * dx;
    auto robust = make({{"type", "lsq"}, {"gate", 0}, {"min_depth", 0.1}, {"max_depth", 5}});
    auto mvtb = make({{"type", "lsq"}, {"variant", "mvtb"}, {"smoothing", 0}});
    CHECK(second_estimate(*robust, bad) == Approx(scale < 0 ? 5.0 : 0.1).epsilon(1e-12));
    const double z_mvtb = second_estimate(*mvtb, bad);
    if (scale < 0)
      CHECK(z_mvtb < 0);  // no guard: the trial would stop as diverged
    else
      CHECK(z_mvtb == Approx(tv.Z0 / scale).epsilon(1e-9));
  }
}

TEST_CASE("lsq robust smooths in inverse depth, with the estimate carried through the motion", "[lsq]") {
  // Frame 1 measures the depth exactly (the first informative frame: eta
  // itself); frame 2's feature is placed where a point at depth Z' would be
  // seen. The exponentially weighted least squares of b = a rho over the two
  // frames, with frame 1's weight |a1|^2 carried to frame 2 by the square of
  // d rho_pred / d rho = (Z1 / Z_pred)^2 (pure translation), gives
  //   1/zhat = (alpha I / Z_pred + |a2|^2 / Z') / (alpha I + |a2|^2),  I = |a1|^2 (Z_pred / Z1)^4.
  const double alpha = 0.6, fx = 1000;
  auto est = make({{"type", "lsq"}, {"smoothing", alpha}, {"gate", 0}});
  const Vec3 X(0.1, -0.05, 1.5);
  const SE3 m(Mat3::Identity(), Vec3(0.01, 0.0, 0.05));
  const SE3 m_inv = m.inverse();
  const Vec3 T = m.translation();
  VecX zt(1), zs(1), zhat(1), zstd(1);
  zt.setConstant(std::nan(""));
  zs.setConstant(1);
  Rng rng(1, 0);
  const Twist v = m.log() / 0.04;
  VecX s(2);
  est->reset();
  Vec3 Xc = X;
  s = Xc.head<2>() / Xc.z();
  est->estimate(Frame{0, s, zt, zs, SE3(), Twist::Zero()}, rng, zhat, zstd);
  const Vec2 q1 = s;  // pure translation: the previous feature needs no derotation
  Xc = m_inv.act(Xc);
  s = Xc.head<2>() / Xc.z();
  est->estimate(Frame{1, s, zt, zs, m_inv, v}, rng, zhat, zstd);
  const double Z1 = Xc.z();
  REQUIRE(zhat[0] == Approx(Z1).epsilon(1e-12));
  // Frame 2: the true point moves on to Z_pred; the feature shows a point at Z'.
  const double Z_pred = Z1 - T.z();
  const double Zp = 0.7 * Z_pred;
  const Vec2 q2 = s;
  const Vec2 a1 = fx * Vec2(q1.x() * T.z() - T.x(), q1.y() * T.z() - T.y());
  const Vec2 a2n(q2.x() * T.z() - T.x(), q2.y() * T.z() - T.y());
  s = q2 + a2n / Zp;
  est->estimate(Frame{2, s, zt, zs, m_inv, v}, rng, zhat, zstd);
  const double I = a1.squaredNorm() * std::pow(Z_pred / Z1, 4);
  const double w2 = (fx * a2n).squaredNorm();
  const double expected = (alpha * I + w2) / (alpha * I / Z_pred + w2 / Zp);
  CHECK(zhat[0] == Approx(expected).epsilon(1e-12));
  CHECK(zhat[0] > Zp);
  CHECK(zhat[0] < Z_pred);
  CHECK(std::abs(1 / zhat[0] - (alpha / Z_pred + (1 - alpha) / Zp)) > 1e-3);  // not a fixed-gain blend
}

TEST_CASE("lsq robust converges on the RVC scene at 0.5 px noise, mvtb diverges", "[lsq]") {
  // The prior 1 m is 83% off the true 6 m. Every seed must end without
  // divergence and below that; most seeds well below (the estimate's absolute
  // error is fixed while the camera moves, then carried to 1 m: docs/lsq.md).
  int good = 0;
  for (int seed = 1; seed <= 10; ++seed) {
    INFO("seed " << seed);
    const Ran r = run(kScene, {"estimator={\"type\": \"lsq\"}", "noise.pixel_sigma=0.5",
                               "control.max_iterations=150", "seed=" + std::to_string(seed)});
    // The noise keeps ||e|| near 1.4 px, above the 0.5 px tolerance: most runs end at max_iterations.
    CHECK((r.r.status == Status::max_iterations || r.r.status == Status::converged));
    CHECK(r.r.depth_error_pct_mean < 83);
    if (r.r.depth_error_pct_mean < 15) ++good;
  }
  CHECK(good >= 8);
  const Ran m = run(kScene, {"estimator={\"type\": \"lsq\", \"variant\": \"mvtb\", \"prior_depth\": 6}",
                             "noise.pixel_sigma=0.5", "seed=1"});
  CHECK(m.r.status == Status::diverged);
}

TEST_CASE("lsq config errors name the key", "[lsq]") {
  auto msg = [](const json& est) {
    try {
      config::parse(base_config(est), "t.json");
    } catch (const config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK_THAT(msg({{"type", "lsq"}, {"variant", "mvtb"}, {"gate", 2}}),
             Catch::Contains("/estimator/gate") && Catch::Contains("robust"));
  CHECK_THAT(msg({{"type", "lsq"}, {"min_depth", 2}, {"max_depth", 1}}),
             Catch::Contains("/estimator/max_depth") && Catch::Contains("min_depth"));
  CHECK_THAT(msg({{"type", "lsq"}, {"smoothing", 1}}), Catch::Contains("/estimator/smoothing"));
  CHECK_THAT(msg({{"type", "lsq"}, {"prior_depth_sigma", 0.3}}), Catch::Contains("/estimator/prior_depth_sigma"));
  CHECK(msg({{"type", "lsq"}, {"variant", "mvtb"}, {"prior_depth", 6}}).empty());
}
