#pragma once
// Point generators for /points given as an object.
#include <cstdint>

#include "ibvs/config/params.hpp"
#include "ibvs/random/rng.hpp"
#include "ibvs/types.hpp"

namespace ibvs::experiment {

/// The stream (seed, 2^64 - 1) of a cloud's nominal draw (the family of streams: experiment/draw.hpp).
inline constexpr std::uint64_t kNominalStream = ~std::uint64_t(0);

/// rows x cols points in the plane Z = center.z, `spacing` apart, centred on
/// `center`, row-major from the top-left (-x, -y) corner.
Points3 grid_points(int rows, int cols, double spacing, const Vec3& center);
/// `count` points uniform in the box center +- size/2; draws x, y, z per point in that order.
void cloud_points(const Vec3& size, const Vec3& center, Rng& rng, Points3& out);
/// The generator's points (a cloud draws from rng; a grid draws nothing).
void generate_points(const PointGenerator& g, Rng& rng, Points3& out);

}  // namespace ibvs::experiment
