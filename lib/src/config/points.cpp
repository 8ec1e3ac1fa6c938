#include "ibvs/config/points.hpp"

namespace ibvs::experiment {

Points3 grid_points(int rows, int cols, double spacing, const Vec3& center) {
  Points3 P(3, rows * cols);
  const double x0 = -0.5 * spacing * (cols - 1), y0 = -0.5 * spacing * (rows - 1);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) P.col(r * cols + c) = center + Vec3(x0 + c * spacing, y0 + r * spacing, 0);
  return P;
}

void cloud_points(const Vec3& size, const Vec3& center, Rng& rng, Points3& out) {
  for (Eigen::Index i = 0; i < out.cols(); ++i)
    for (int a = 0; a < 3; ++a) out(a, i) = center[a] + size[a] * (rng.uniform() - 0.5);
}

void generate_points(const PointGenerator& g, Rng& rng, Points3& out) {
  switch (g.kind) {
    case PointGenerator::Kind::grid: out = grid_points(g.rows, g.cols, g.spacing, g.center); break;
    case PointGenerator::Kind::cloud:
      out.resize(3, g.count);
      cloud_points(g.size, g.center, rng, out);
      break;
    case PointGenerator::Kind::none: break;
  }
}

}  // namespace ibvs::experiment
