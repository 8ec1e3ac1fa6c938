#pragma once
// The plane of a set of image points from their depths: what lines, circles
// and moments need in their interaction matrices, from whatever depths the
// estimator gives (the true ones fit it exactly).
#include "ibvs/types.hpp"

namespace ibvs {

/// (A, B, C) of 1/Z = A x + B y + C: least squares over the points s = (x0, y0, ...)
/// with depths z (3x3 normal equations; at least 3 points not on one image line).
/// With fewer, or collinear points, the fronto-parallel plane through their mean
/// inverse depth (A = B = 0).
Vec3 inverse_depth_plane(const VecX& s, const VecX& z);

}  // namespace ibvs
