#pragma once
// What `gpf` and `ekf` share besides the point model: the prior, the process
// noise and the measurement noise, as config keys with one meaning for both,
// so the two filters compare fairly.
#include <string>
#include <vector>

#include "ibvs/config/keys.hpp"
#include "ibvs/config/fields.hpp"
#include "ibvs/config/reader.hpp"
#include "ibvs/estimation/depth_estimator.hpp"
#include "ibvs/estimation/point_model.hpp"

namespace ibvs::point_model {

struct FilterCommon {
  Param param = Param::inverse_depth;
  config::PerPoint prior_depth{1.0, {}};  // m, for all points or one each
  config::PerPoint prior_sigma{0.3, {}};  // m
  bool has_range = false;      // prior_depth_range given: a uniform depth prior
  double range_lo = 0, range_hi = 0;
  bool has_process_noise = false;  // process_noise given: it wins over the setup's velocity noise
  double sv = 0, sw = 0;       // process noise: m/s and rad/s per twist component (when given)
  double min_sv = 0, min_sw = 0;  // floor of the default rule (m/s, rad/s)
  double pixel_sigma = -1;     // px; < 0: the setup's
  double min_pixel_sigma = 0.2;
};

/// The keys both filters read, bound to FilterCommon.
const config::Fields<FilterCommon>& common_fields();
/// Reads them (reporting problems into r's diagnostics).
FilterCommon parse_common(config::ObjectReader& r);

/// The pixel noise the filter assumes: its own key or the setup's, floored.
double pixel_sigma(const FilterCommon& c, const EstimatorSetup& setup);
/// The twist noise the filter assumes, (m/s, rad/s) per component: process_noise
/// when given, else the setup's velocity noise floored by min_process_noise.
Vec2 process_sigma(const FilterCommon& c, const EstimatorSetup& setup);
/// Covariance of a measured feature in normalized coordinates for that noise.
Mat2 feature_cov(const Pinhole& cam, double sigma_px);
/// The prior belief of a point first seen at s (paper eq. 9), at the prior
/// depth, or at depth Z0 when given (> 0: sequential initialization).
Gaussian3 prior_belief(const FilterCommon& c, Eigen::Index i, const Vec2& s, const Mat2& Sigma_s, double Z0 = 0);
/// Limits of make_spd for the parametrization. Same result as make_spd with
/// those limits, bit for bit; a Cholesky pre-check skips the eigen-solver when
/// the covariance is safely positive definite (the common case).
void keep_spd(Param m, Mat3& cov, const Mat3& fallback);
/// Whether the symmetric S has every eigenvalue in [2 max(floor, rel trace), ceil / 2]
/// (a sufficient condition, checked by Cholesky): make_spd leaves it unchanged then.
bool safely_inside(const Mat3& S, double floor, double ceil, double rel);

}  // namespace ibvs::point_model
