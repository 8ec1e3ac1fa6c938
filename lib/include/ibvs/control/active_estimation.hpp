#pragma once
// Active depth estimation in the null space of the norm task (Spica, Robuffo
// Giordano & Chaumette, IJRR 2017; Spica & Robuffo Giordano, TRO 2014).
//
// For point i with normalized feature (x, y), the depth enters the image
// motion through the observer's regressor (docs/observer.md)
//
//   Omega_i^T = A_i v_t,   A_i = [-1 0 x; 0 -1 y],   v_t the translational twist,
//
// and the estimation error of every depth observer/filter of this tool
// converges at a rate set by sigma_i^2 = |Omega_i|^2 = v_t^T M_i v_t, M_i = A_i^T A_i
// (zero only when v_t is along the point's ray). With all points stacked,
// Omega Omega^T is diagonal and its smallest eigenvalue is min_i sigma_i^2:
// the excitation this module raises.
//
// The active twist z = s u lies in the null space of the norm task: u is the
// unit vector of range(P) that maximizes the uncertainty-weighted excitation
// u^T P Mbar P u, Mbar = diag(sum_i w_i M_i, 0), w_i the points' relative
// uncertainties (its top eigenvector), and s >= 0 the smallest speed for which
// min_i sigma_i^2(v_task + s u) reaches the target, capped by max_speed. The
// term fades linearly to 0 as the worst uncertainty falls from 2 goal to goal.
// Nothing allocates.
#include "ibvs/types.hpp"

namespace ibvs {

struct ActiveEstimation {
  bool enabled = false;
  double target_excitation = 0.0025;  // m^2/s^2: min_i sigma_i^2 sought
  double max_speed = 0.05;            // m/s, |z_t| at most
  double uncertainty_goal = 0.005;    // relative depth uncertainty at which the term is off
};

/// sigma_i^2 = |A_i v_t|^2 of point i (planar regressor), m^2/s^2.
double point_excitation(const Vec2& s, const Twist& v);
/// min_i sigma_i^2 over the stacked features s = (x0, y0, x1, y1, ...).
double excitation(const VecX& s, const Twist& v);

/// The fade factor in [0, 1] from the worst relative uncertainty u_max:
/// 1 at u_max >= 2 goal, 0 at u_max <= goal, linear between.
double active_fade(double u_max, double goal);

/// The active twist z (in range(P)) for the task twist v_task, the features s,
/// the points' relative uncertainties u (weights) and the fade f. `dir` keeps
/// the direction of the previous call so that the eigenvector's sign does not
/// flip between iterations (zero on the first call). Returns z (zero when off).
Twist active_velocity(const ActiveEstimation& a, const VecX& s, const VecX& u, double fade, const Mat6& P,
                      const Twist& v_task, Twist& dir);

}  // namespace ibvs
