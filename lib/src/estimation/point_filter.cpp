#include "point_filter.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

namespace ibvs::point_model {

const config::Fields<FilterCommon>& common_fields() {
  using F = config::Fields<FilterCommon>;
  using C = FilterCommon;
  using config::above;
  using config::at_least;
  using config::Kind;
  static const F f{
      F::choice("parametrization", &C::param, "\"inverse_depth\"",
                "State of each point: cartesian (X, Y, Z) as in the paper, or inverse_depth (x, y, 1/Z), in which the "
                "pixel likelihood is Gaussian.",
                {{"cartesian", Param::cartesian}, {"inverse_depth", Param::inverse_depth}}),
      F::per_point("prior_depth", &C::prior_depth, "1",
                   "Prior depth of the points at the first frame, m: one for all, or one per point.", above(0)),
      F::per_point("prior_depth_sigma", &C::prior_sigma, "0.3",
                   "Standard deviation of the prior depth, m: one for all, or one per point.", above(0)),
      // The pairs depend on each other and on the keys above: read by parse_common.
      F::other("prior_depth_range", Kind::pair, "null",
               "[min, max] m: a uniform prior depth instead of prior_depth +- prior_depth_sigma (moment-matched: in Z for "
               "cartesian, in 1/Z for inverse_depth).",
               above(0)),
      F::other("process_noise", Kind::pair, "null",
               "[m/s, deg/s]: assumed error per component of the commanded twist; Q = dt^2 (sv^2 I + sw^2 [X]x [X]x^T) "
               "for a point X (default: noise.velocity_sigma, floored by min_process_noise).",
               at_least(0)),
      F::other("min_process_noise", Kind::pair, "[0, 0]",
               "[m/s, deg/s]: floor of the default process noise. 0: the filter assumes the simulation's actuation "
               "noise exactly, which keeps its sigma consistent (docs/consistency.md); the paper's gpf (sampling iid) "
               "needs about [0.0005, 0.025] against the collapse of its belief.",
               at_least(0)),
      // null: the setup's noise.pixel_sigma (the member keeps its -1).
      F::number("pixel_sigma", &C::pixel_sigma, "null",
                "Measurement noise the filter assumes, px (default: noise.pixel_sigma).", at_least(0)),
      F::number("min_pixel_sigma", &C::min_pixel_sigma, "0.2",
                "Floor of the assumed pixel noise, px (a noise-free simulation still needs a likelihood of some width).",
                above(0)),
  };
  return f;
}

namespace {
/// Reads [a, b] with both finite and a check on them; returns false (reported) otherwise.
bool read_pair(config::ObjectReader& r, std::string_view key, const char* what, double& a, double& b) {
  const config::json* v = r.raw(key);
  if (!v || v->is_null()) return false;
  if (!v->is_array() || v->size() != 2 || !(*v)[0].is_number() || !(*v)[1].is_number() ||
      !std::isfinite((*v)[0].get<double>()) || !std::isfinite((*v)[1].get<double>())) {
    r.diag().error(r.path_of(key), fmt::format("expected {}, found {}", what, config::show(*v)));
    return false;
  }
  a = (*v)[0].get<double>();
  b = (*v)[1].get<double>();
  return true;
}
}  // namespace

FilterCommon parse_common(config::ObjectReader& r) {
  FilterCommon c;
  common_fields().read(r, c);
  double lo = 0, hi = 0;
  if (read_pair(r, "prior_depth_range", "[min, max] depths in m", lo, hi)) {
    if (!(lo > 0 && hi > lo)) {
      r.diag().error(r.path_of("prior_depth_range"),
                     fmt::format("expected 0 < min < max, found [{}, {}]", lo, hi));
    } else if (r.has("prior_depth") || r.has("prior_depth_sigma")) {
      r.diag().error(r.path_of("prior_depth_range"),
                     "give either prior_depth_range or prior_depth / prior_depth_sigma, not both");
    } else {
      c.has_range = true, c.range_lo = lo, c.range_hi = hi;
    }
  }
  for (const char* key : {"process_noise", "min_process_noise"}) {
    double sv = 0, sw_deg = 0;
    if (!r.has(key) || !read_pair(r, key, "[m/s, deg/s], two numbers >= 0", sv, sw_deg)) continue;
    if (!(sv >= 0 && sw_deg >= 0)) {
      r.diag().error(r.path_of(key), fmt::format("expected [m/s, deg/s], two numbers >= 0, found [{}, {}]", sv, sw_deg));
      continue;
    }
    const double sw = sw_deg * std::numbers::pi / 180.0;
    if (key[0] == 'p') {
      c.has_process_noise = true, c.sv = sv, c.sw = sw;
    } else {
      c.min_sv = sv, c.min_sw = sw;
    }
  }
  return c;
}

double pixel_sigma(const FilterCommon& c, const EstimatorSetup& setup) {
  const double s = c.pixel_sigma >= 0 ? c.pixel_sigma : setup.pixel_sigma;
  return std::max(s, c.min_pixel_sigma);
}

Vec2 process_sigma(const FilterCommon& c, const EstimatorSetup& setup) {
  if (c.has_process_noise) return {c.sv, c.sw};
  return {std::max(setup.velocity_sigma_v, c.min_sv), std::max(setup.velocity_sigma_w, c.min_sw)};
}

Mat2 feature_cov(const Pinhole& cam, double sigma_px) {
  Mat2 S = Mat2::Zero();
  S(0, 0) = std::pow(sigma_px / cam.fx, 2);
  S(1, 1) = std::pow(sigma_px / cam.fy, 2);
  return S;
}

Gaussian3 prior_belief(const FilterCommon& c, Eigen::Index i, const Vec2& s, const Mat2& Sigma_s, double Z0) {
  double Z = c.prior_depth[i], sZ = c.prior_sigma[i];
  if (c.has_range) {
    if (c.param == Param::cartesian) {
      Z = 0.5 * (c.range_lo + c.range_hi);
      sZ = (c.range_hi - c.range_lo) / std::sqrt(12.0);
    } else {
      const double rho = 0.5 * (1 / c.range_lo + 1 / c.range_hi);
      const double s_rho = (1 / c.range_lo - 1 / c.range_hi) / std::sqrt(12.0);
      Z = 1 / rho;
      sZ = s_rho * Z * Z;  // init() maps it back to s_rho
    }
  }
  if (Z0 > 0) {
    // Sequential start: centred on another point's estimate, with the prior's relative spread.
    sZ *= Z0 / Z;
    Z = Z0;
  }
  return init(c.param, s, Sigma_s, Z, sZ);
}

bool safely_inside(const Mat3& S, double floor, double ceil, double rel) {
  // For a symmetric S, every eigenvalue lies in [lambda_min, trace] once S is
  // positive definite, so the eigen-solver's clamp to [max(floor, rel lambda_max), ceil]
  // leaves S alone if S - 2 t I is positive definite with t = max(floor, rel trace)
  // and trace < ceil / 2. The factors 2 are margins far above the solver's round-off
  // (~1e-16 lambda_max against rel = 1e-12), so "inside" here implies "unchanged" there.
  const double tr = S(0, 0) + S(1, 1) + S(2, 2);
  if (!(tr > 0 && tr < 0.5 * ceil)) return false;
  const double t = 2 * std::max(floor, rel * tr);
  // Unrolled 3x3 Cholesky of S - t I: every pivot must be positive.
  const double a = S(0, 0) - t;
  if (!(a > 0)) return false;
  const double l10 = S(1, 0) / std::sqrt(a), l20 = S(2, 0) / std::sqrt(a);
  const double b = S(1, 1) - t - l10 * l10;
  if (!(b > 0)) return false;
  const double l21 = (S(2, 1) - l20 * l10) / std::sqrt(b);
  const double c = S(2, 2) - t - l20 * l20 - l21 * l21;
  return c > 0;
}

void keep_spd(Param m, Mat3& cov, const Mat3& fallback) {
  // Floors far below any physical variance (m^2, or normalized^2 and (1/m)^2).
  (void)m;
  constexpr double floor = 1e-20, ceil = 1e6, rel = 1e-12;
  // The common case, a healthy covariance: make_spd would return its symmetric
  // part unchanged; a Cholesky pre-check (~20 ns) proves it without the
  // iterative eigen-decomposition (~330 ns). Same bits either way.
  if (cov.allFinite()) {
    const Mat3 S = 0.5 * (cov + cov.transpose());
    if (safely_inside(S, floor, ceil, rel)) {
      cov = S;
      return;
    }
  }
  make_spd(cov, floor, ceil, rel, fallback);
}

}  // namespace ibvs::point_model
