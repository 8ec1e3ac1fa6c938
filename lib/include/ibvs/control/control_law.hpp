#pragma once
// The IBVS control law v = -lambda * pinv(L_hat) * e, with ViSP's adaptive
// gain and an optional saturation that keeps the twist's direction.
#include <optional>

#include "ibvs/control/active_estimation.hpp"
#include "ibvs/control/large_projection.hpp"
#include "ibvs/control/pinv.hpp"
#include "ibvs/types.hpp"

namespace ibvs {

/// Which depths and features build L_hat (spec "Control law").
enum class Interaction { current, desired, mean };

/// classic: v = -lambda pinv(L) e; large_projection: the norm task with a
/// five-dimensional null space (control/large_projection.hpp).
enum class ControlLaw { classic, large_projection };

/// ViSP's vpAdaptiveGain: lambda(x) = a exp(-b x) + c with a = lambda_0 - lambda_inf,
/// b = slope_0 / a, c = lambda_inf; lambda(0) = lambda_0, lambda(inf) = lambda_inf.
struct AdaptiveGain {
  double lambda_0 = 4, lambda_inf = 0.4, slope_0 = 30;
  double operator()(double x) const;
};

struct ControlParams {
  double gain = 0.5;
  double dt = 0.04;
  Interaction interaction = Interaction::current;
  std::optional<AdaptiveGain> adaptive;
  double max_translation_velocity = 0;  // m/s; 0 = no saturation
  double max_rotation_velocity = 0;     // rad/s; 0 = no saturation
  ControlLaw law = ControlLaw::classic;
  LargeProjection large_projection;
  ActiveEstimation active;  // used with law = large_projection
  int measurement_delay = 0;  // frames: the controller and the estimators see frame k - d at k
  int command_delay = 0;      // frames: the twist executed over [k, k + 1) is the one computed at k - d
};

/// Scales the whole twist by one factor so |v| <= vmax and |w| <= wmax (0 = no limit).
/// Returns the factor applied (1 when nothing was saturated).
double saturate(Twist& v, double vmax, double wmax);

/// The classic law from x = pinv(L_hat) e: v = -lambda(|x|_inf) x, then saturation.
/// Returns the gain used.
double control_law(const ControlParams& p, const Vec6& Le, Twist& v);

/// Control law on a prepared L_hat: v = -lambda(|pinv(L) e|_inf) pinv(L) e, then saturation.
/// Returns the gain used.
double control_velocity(const ControlParams& p, const MatX6& L_hat, const VecX& e, PinvSolver& pinv,
                        Twist& v);

}  // namespace ibvs
