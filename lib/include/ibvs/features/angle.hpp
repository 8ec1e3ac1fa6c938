#pragma once
// The error of an angle feature, wrapped as ViSP wraps it.
#include <cmath>

namespace ibvs {

/// a - b wrapped into [-pi, pi] by whole turns, as ViSP wraps its angle errors
/// (vpFeaturePointPolar::error, vpFeatureLine::error: +-pi kept). Differences
/// beyond four turns are reduced in one step; a non-finite one is returned as is.
inline double angle_difference(double a, double b) {
  double d = a - b;
  if (!(std::abs(d) <= 8 * M_PI)) return std::isfinite(d) ? std::remainder(d, 2 * M_PI) : d;
  while (d < -M_PI) d += 2 * M_PI;
  while (d > M_PI) d -= 2 * M_PI;
  return d;
}

}  // namespace ibvs
