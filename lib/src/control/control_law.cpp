#include "ibvs/control/control_law.hpp"

#include <algorithm>
#include <cmath>

namespace ibvs {

double AdaptiveGain::operator()(double x) const {
  const double a = lambda_0 - lambda_inf;
  if (a == 0) return lambda_inf;  // constant gain: b would be undefined
  const double b = slope_0 / a;
  return a * std::exp(-b * x) + lambda_inf;
}

double saturate(Twist& v, double vmax, double wmax) {
  double f = 1.0;  // the norms only where a limit is set (most configs set none)
  if (vmax > 0) {
    const double nv = v.head<3>().norm();
    if (nv > vmax) f = std::min(f, vmax / nv);
  }
  if (wmax > 0) {
    const double nw = v.tail<3>().norm();
    if (nw > wmax) f = std::min(f, wmax / nw);
  }
  if (f < 1.0) v *= f;
  return f;
}

double control_velocity(const ControlParams& p, const MatX6& L_hat, const VecX& e, PinvSolver& pinv,
                        Twist& v) {
  Vec6 Le;
  pinv.solve(L_hat, e, Le);
  return control_law(p, Le, v);
}

double control_law(const ControlParams& p, const Vec6& Le, Twist& v) {
  const double lambda = p.adaptive ? (*p.adaptive)(Le.cwiseAbs().maxCoeff()) : p.gain;
  v = -lambda * Le;
  saturate(v, p.max_translation_velocity, p.max_rotation_velocity);
  return lambda;
}

}  // namespace ibvs
