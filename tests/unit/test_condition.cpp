// cond_L, the trace's condition number of L_hat: condition_number() against
// Eigen's JacobiSVD of L (another algorithm, on L itself rather than L^T L),
// against the closed form of a centred square, and the column against the
// matrix each interaction mode says the law used, rebuilt from the trace row.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/SVD>

#include "ibvs/features/interaction.hpp"
#include "ibvs/io/csv.hpp"
#include "ibvs/io/trace_writer.hpp"
#include "ibvs/scenario/config.hpp"
#include "ibvs/sim/trial.hpp"
#include "support/cli.hpp"
#include "support/trace_rows.hpp"
#include "support/random_matrix.hpp"

using namespace ibvs;

namespace {

double svd_condition(const MatX& L) {
  const VecX sv = Eigen::JacobiSVD<MatX>(L).singularValues();  // descending
  return sv[0] / sv[sv.size() - 1];
}

/// cond_2 of the stacked L of four points (+-a, +-a) at depth Z, in closed form.
/// L^T L splits into the blocks {vz}: 8a^2/Z^2, {wz}: 8a^2, and twice (for
/// {vx, wy} and {vy, wx}) M = 4 [1/Z^2, b/Z; b/Z, b^2 + a^4], b = 1 + a^2,
/// with trace T = 4 (1/Z^2 + b^2 + a^4) and det 16 a^4 / Z^2.
double square_condition(double a, double Z) {
  const double T = 4 * (1 / (Z * Z) + std::pow(1 + a * a, 2) + std::pow(a, 4));
  const double D = 16 * std::pow(a, 4) / (Z * Z);
  const double r = std::sqrt(T * T - 4 * D);
  const std::vector<double> lambda = {8 * a * a / (Z * Z), 8 * a * a, (T + r) / 2, (T - r) / 2};
  double lo = lambda[0], hi = lambda[0];
  for (double l : lambda) lo = std::min(lo, l), hi = std::max(hi, l);
  return std::sqrt(hi / lo);
}

MatX6 square_interaction(double a, double Z) {
  MatX6 L(8, 6);
  const double xy[4][2] = {{-a, -a}, {a, -a}, {a, a}, {-a, a}};
  for (int i = 0; i < 4; ++i) L.middleRows<2>(2 * i) = interaction_matrix(xy[i][0], xy[i][1], Z);
  return L;
}

using Rows = test::TraceRows;

}  // namespace

TEST_CASE("condition_number agrees with JacobiSVD of L on random matrices", "[condition]") {
  Rng rng(7, 0);
  for (const Eigen::Index rows : {6, 8, 12, 40}) {
    // A chosen spectrum: cond from 1 to 1e6, where the pseudo-inverse starts truncating.
    for (const double cond : {1.0, 3.0, 1e2, 1e4, 1e6}) {
      INFO("rows " << rows << ", cond " << cond);
      Vec6 sv;
      for (int j = 0; j < 6; ++j) sv[j] = std::pow(cond, -j / 5.0);
      const MatX U = test::random_orthonormal(rng, rows, 6), V = test::random_orthonormal(rng, 6, 6);
      const MatX6 L = 2.5 * U * sv.asDiagonal() * V.transpose();
      CHECK(svd_condition(L) == Approx(cond).epsilon(1e-9));
      // Squaring L costs accuracy in sigma_min: about eps cond^2 relative.
      CHECK(condition_number(L) == Approx(svd_condition(L)).epsilon(std::max(1e-12, 1e-14 * cond * cond)));
    }
    const MatX6 G = test::random_gaussian(rng, rows, 6);
    CHECK(condition_number(G) == Approx(svd_condition(G)).epsilon(1e-10));
  }
}

TEST_CASE("condition_number of a centred square matches the closed form", "[condition]") {
  for (const double a : {0.05, 0.1 / 0.75, 0.3})
    for (const double Z : {0.5, 1.0, 2.0}) {
      INFO("a " << a << ", Z " << Z);
      const MatX6 L = square_interaction(a, Z);
      CHECK(condition_number(L) == Approx(square_condition(a, Z)).epsilon(1e-10));
      CHECK(svd_condition(L) == Approx(square_condition(a, Z)).epsilon(1e-10));
    }
  // Farther away the translational columns shrink like 1/Z: worse conditioned.
  CHECK(condition_number(square_interaction(0.1, 4.0)) > 2 * condition_number(square_interaction(0.1, 1.0)));
}

TEST_CASE("condition_number is infinite for a rank-deficient L", "[condition]") {
  MatX6 L = square_interaction(0.1, 1.0);
  L.col(2).setZero();  // no vz: rank 5, L^T L has an exact zero row and column
  CHECK(std::isinf(condition_number(L)));
  // A point feature gives 2 rows: one point alone has rank 2.
  const MatX6 one = interaction_matrix(0.1, -0.2, 1.0);
  CHECK(std::isinf(condition_number(one)));
}

TEST_CASE("trace column cond_L is the condition of the L_hat each interaction mode uses", "[condition][trace]") {
  for (const char* mode : {"current", "desired", "mean"}) {
    INFO("interaction " << mode);
    const std::vector<std::string> sets = {std::string("control.interaction=") + mode, "estimator.type=\"constant\"",
                                           "estimator.depth=0.9", "control.max_iterations=60"};
    const Config c = config::load(test::source_path("configs/visp-tutorial.json"), sets);
    Workspace ws(c);
    Rows got;
    const TrialSetup setup = TrialSetup::nominal(c);
    run_trial(c, ws, setup, &got);
    const std::vector<std::string> names = io::trace_columns(ws.n, *ws.estimator);
    REQUIRE(names.back() == "cond_L");
    REQUIRE(got.rows.size() > 30);
    const MatX6 L_star = square_interaction(0.1 / 0.75, 0.75);  // the config's desired image
    for (const auto& row : got.rows) {
      REQUIRE(row.size() == names.size());
      MatX6 L(8, 6);
      for (int i = 0; i < 4; ++i) {
        const Vec2 s = c.camera.to_normalized({std::stod(row[16 + 5 * i]), std::stod(row[17 + 5 * i])});
        L.middleRows<2>(2 * i) = interaction_matrix(s.x(), s.y(), std::stod(row[19 + 5 * i]));  // zhat_i
      }
      const MatX6 used = std::string(mode) == "current" ? L : std::string(mode) == "desired" ? L_star
                                                                                        : MatX6(0.5 * (L + L_star));
      CHECK(std::stod(row.back()) == Approx(svd_condition(used)).epsilon(1e-8));
    }
    if (std::string(mode) == "desired")
      CHECK(std::stod(got.rows[0].back()) == Approx(square_condition(0.1 / 0.75, 0.75)).epsilon(1e-10));
  }
}

TEST_CASE("interaction_condition is NaN before the first step", "[condition]") {
  const Config c = config::load(test::source_path("configs/visp-tutorial.json"));
  Workspace ws(c);
  const TrialSetup setup = TrialSetup::nominal(c);
  Trial t(c, ws, setup);
  CHECK(std::isnan(t.interaction_condition()));
  t.step();
  CHECK(std::isfinite(t.interaction_condition()));
  CHECK(t.interaction_condition() >= 1);
}
