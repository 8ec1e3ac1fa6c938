#include "ibvs/control/large_projection.hpp"

#include <cmath>

namespace ibvs {

double switch_weight(double r, double lo, double hi) {
  if (r <= lo) return 0;
  if (r >= hi) return 1;
  return 1.0 / (1.0 + std::exp(-12.0 * (r - lo) / (hi - lo) + 6.0));
}

NormTask norm_task(const MatX6& L, const VecX& e) {
  NormTask t;
  t.g.noalias() = L.transpose() * e;
  t.gg = t.g.squaredNorm();
  t.ee = e.squaredNorm();
  // |g| <= |L| |e|; below 1e-8 of that bound the direction g/|g| is round-off.
  const double bound2 = L.squaredNorm() * t.ee;
  t.defined = t.ee > 0 && t.gg > 1e-16 * bound2;
  return t;
}

Twist norm_velocity(const NormTask& t, double lambda) {
  if (!t.defined) return Twist::Zero();
  return (-lambda * t.ee / t.gg) * t.g;
}

Mat6 norm_projector(const NormTask& t) {
  if (!t.defined) return Mat6::Identity();
  return Mat6::Identity() - (t.g * t.g.transpose()) / t.gg;
}

}  // namespace ibvs
