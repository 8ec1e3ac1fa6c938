#pragma once
// The large projection operator of Marey & Chaumette (ICRA 2010), as used by
// Spica, Robuffo Giordano & Chaumette (IJRR 2017) to couple active depth
// estimation with IBVS. The servo regulates the scalar ||e|| instead of e:
//
//   d||e||/dt = J v,   J = e^T L / ||e||           (a 1 x 6 task)
//   v = -lambda ||e|| J^+ + P z
//     = -lambda ||e||^2 g / (g^T g) + P z,          g = L^T e
//   P = I - J^+ J = I - g g^T / (g^T g)             (rank 5)
//
// so ||e|| decays as exp(-lambda t) whatever z is, and z moves the camera in
// the five-dimensional null space left by the norm task. As e -> 0 the task
// direction e / ||e|| is dominated by noise and g can vanish with e != 0, so a
// switch blends back to the classic law near convergence (Marey & Chaumette's
// sigmoid): v = w v_norm + (1 - w) v_classic, null-space term w P z.
#include "ibvs/types.hpp"

namespace ibvs {

/// Switch thresholds as fractions of the initial ||e||: the norm law for
/// ||e|| >= high ||e_0||, the classic law below low ||e_0||.
struct LargeProjection {
  double switch_low = 0.02;
  double switch_high = 0.2;
  /// The twist far from the goal: `classic` the classic law throughout, so
  /// that only w P z is added; `norm` the norm law above. Both give the same
  /// d||e||/dt = -lambda ||e|| (when e is in the range of L), and P z leaves it
  /// alone, but the classic one keeps the classic path and pace where the norm
  /// law's gradient direction chatters or turns a distant target out of view:
  /// hence the default.
  enum class Primary { norm, classic } primary = Primary::classic;
};

/// Marey & Chaumette's sigmoid in r = ||e|| / ||e_0||: 0 below lo, 1 above hi,
/// 1 / (1 + exp(-12 (r - lo) / (hi - lo) + 6)) between (0.0025 and 0.9975 at the ends).
double switch_weight(double r, double lo, double hi);

/// The norm task's pieces for a given L_hat and e: g = L^T e and |g|^2.
struct NormTask {
  Vec6 g = Vec6::Zero();
  double gg = 0;   // g^T g
  double ee = 0;   // ||e||^2
  /// False when g is too small against ||L|| ||e|| for the task to be defined
  /// (e near the null space of L^T): then only the classic law is used.
  bool defined = false;
};
NormTask norm_task(const MatX6& L, const VecX& e);

/// v = -lambda ||e||^2 g / (g^T g): the minimal-norm twist with d||e||/dt = -lambda ||e||.
Twist norm_velocity(const NormTask& t, double lambda);
/// P = I - g g^T / (g^T g), the orthogonal projector onto the null space of the norm task.
Mat6 norm_projector(const NormTask& t);

}  // namespace ibvs
