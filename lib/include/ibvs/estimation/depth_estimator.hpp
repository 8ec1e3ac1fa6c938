#pragma once
// The depth-estimator interface. The loop calls estimate() once per
// iteration with what a real robot would have: the measured features and the
// motion it commanded since the previous frame. Oracle estimators (true,
// noisy) may also read the true depths; filters must not.
#include <memory>
#include <span>
#include <string_view>

#include "ibvs/camera/pinhole.hpp"
#include "ibvs/geometry/se3.hpp"
#include "ibvs/random/rng.hpp"
#include "ibvs/types.hpp"

namespace ibvs {

/// What an estimator knows for a whole experiment (fixed at construction).
struct EstimatorSetup {
  Pinhole camera;
  Eigen::Index n_points = 0;
  double pixel_sigma = 0;  // px, the measurement noise the simulator adds
  double dt = 0.04;
  double velocity_sigma_v = 0;  // m/s per component, the actuation noise the simulator adds
  double velocity_sigma_w = 0;  // rad/s per component
};

/// What the estimator sees at iteration k.
struct Frame {
  int k = 0;
  const VecX& s;        // measured normalized features (x0, y0, x1, y1, ...)
  const VecX& z_true;   // true depths: for oracle estimators only
  const VecX& z_star;   // depths at the desired pose
  const SE3& cMc_prev;  // commanded motion: previous camera frame in this one (identity at k = 0)
  const Twist& v_prev;  // commanded twist held over the last dt (zero at k = 0)
  /// Null: every point is seen. Else seen[i] == 0 for a point hidden in this
  /// frame (/occlusion; never at k = 0): s holds NaN there, and the estimator
  /// carries that point's estimate through the frame with the motion alone.
  const unsigned char* seen = nullptr;
  bool is_seen(Eigen::Index i) const { return !seen || seen[i]; }
};

class DepthEstimator {
 public:
  virtual ~DepthEstimator() = default;

  /// Starts a new trial: forget all state. Called before the frame k = 0.
  virtual void reset() {}
  /// Depths handed to the controller (zhat, size N) and their standard
  /// deviations (zstd; NaN where the estimator has none).
  virtual void estimate(const Frame& f, Rng& rng, VecX& zhat, VecX& zstd) = 0;

  /// Relative depth uncertainty of each point after the last estimate, for the
  /// active-estimation term: by default zstd / zhat where every zstd is finite
  /// (gpf, ekf). Estimators with a convergence model but no variance (the
  /// observer) override it. Returns false when the estimator has neither.
  virtual bool uncertainty(const VecX& zhat, const VecX& zstd, Eigen::Ref<VecX> u) const {
    if (zstd.size() == 0 || !zstd.allFinite()) return false;
    u = zstd.cwiseQuotient(zhat).cwiseAbs();
    return true;
  }

  /// Whether estimate() draws from the trial's random stream (then two trials
  /// differ even from the same start without noise): `ibvs mc` warns when nothing does.
  virtual bool draws_random() const { return false; }

  /// Estimates (point, iteration) since reset() that sat at the estimator's own
  /// depth clamp: a sign that its prior or gains are outside its basin. 0 for
  /// estimators without a clamp.
  virtual long long clamped_estimates() const { return 0; }

  /// Extra per-point trace columns (name "ess" gives ess_0, ess_1, ...).
  virtual std::span<const std::string_view> extra_columns() const { return {}; }
  /// Values of the extra columns after the last estimate: out(j, i) for column j, point i.
  virtual void extra_values(Eigen::Ref<MatX> out) const { (void)out; }
};

}  // namespace ibvs
