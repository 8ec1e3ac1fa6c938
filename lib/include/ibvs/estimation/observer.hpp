#pragma once
// The nonlinear depth observer of De Luca, Oriolo & Robuffo Giordano (IJRR
// 2008) in the general form of Spica & Robuffo Giordano (CDC 2013) and Spica,
// Robuffo Giordano & Chaumette (TRO 2014), for one static point seen by a
// camera with known twist v = (v, w):
//
//   measured xi, unknown chi:   xi' = f_m(xi, v) + Omega^T(xi, v) chi
//                               chi' = f_u(xi, chi, v)
//   observer:                   xi_hat'  = f_m + Omega^T chi_hat + H (xi - xi_hat)
//                               chi_hat' = f_u(xi, chi_hat) + alpha Omega (xi - xi_hat)
//
//   planar:    xi = (x, y, 1) = X / Z,    chi = 1/Z   (the third entry is fixed)
//   spherical: xi = X / |X| (unit),        chi = 1/|X|
//
// In both, X = xi / chi. Omega is a 1 x m row, kept here as the column
// Omega^T (a Vec3, third entry 0 for planar), so one code serves both.
// The discrete step used at the frame rate is predict() (exact rigid motion of
// the estimated point) followed by correct() (the innovation terms integrated
// in closed form over dt); docs/observer.md derives both. Nothing allocates.
#include "ibvs/geometry/se3.hpp"
#include "ibvs/types.hpp"

namespace ibvs::observer {

enum class Projection { planar, spherical };

/// Estimate of one point: xi_hat (planar (x, y, 1), spherical unit) and chi_hat.
struct State {
  Vec3 xi = Vec3(0, 0, 1);
  double chi = 1;
};

/// Gains: alpha (1/m^2), the rule for H = c I, and h (1/s):
/// critical: c = max(2 sqrt(alpha) sigma, h), sigma = |Omega| (critical damping of the
///           error along Omega^T; Spica & Robuffo Giordano 2013, sec. III: c_i = 2 sqrt(alpha) sigma_i);
/// fixed:    c = h.
struct Gains {
  double alpha = 500;
  bool critical = true;
  double h = 1;
};

/// xi of a measured normalized feature s = (x, y).
Vec3 feature(Projection p, const Vec2& s);
/// The camera-frame point an estimate stands for, X = xi / chi.
inline Vec3 point(const State& e) { return e.xi / e.chi; }
/// The exact (xi, chi) of a camera-frame point (in front: Z > 0 for planar).
State state_of_point(Projection p, const Vec3& X);
/// Depth Z = xi_z / chi handed to the controller (planar: 1 / chi).
inline double depth(const State& e) { return e.xi.z() / e.chi; }

/// Omega^T(xi, v): how chi enters xi'. Planar (x vz - vx, y vz - vy, 0);
/// spherical (xi xi^T - I) v (TRO 2014, eq. 7).
Vec3 omega(Projection p, const Vec3& xi, const Twist& v);
/// f_m(xi, v): the known part of xi'. Planar: the rotational columns of the
/// interaction matrix times w; spherical [xi]x w.
Vec3 f_m(Projection p, const Vec3& xi, const Twist& v);
/// f_u(xi, chi, v) = chi'. Planar vz chi^2 + (y wx - x wy) chi; spherical chi^2 xi^T v.
double f_u(Projection p, const Vec3& xi, double chi, const Twist& v);
/// Excitation of one point: the smallest eigenvalue of Omega Omega^T, which
/// for one unknown (Omega a row) is |Omega|^2, m^2/s^2. The depth is
/// observable while it is > 0; it sets the convergence rate sqrt(alpha) |Omega|.
inline double excitation(Projection p, const Vec3& xi, const Twist& v) { return omega(p, xi, v).squaredNorm(); }

/// The innovation gain c of H = c I for sigma = |Omega| (1/s).
double parallel_gain(const Gains& g, double sigma);

/// Prediction: the estimated point moved through the known rigid motion,
/// X_hat <- cMc_prev X_hat, exact for a static point however large the motion
/// (it is the exact flow of the observer without its innovation terms).
/// Returns false, leaving e as it was, when the moved point is not in front.
bool predict(Projection p, const SE3& cMc_prev, State& e);

/// Correction: the innovation terms alone over dt with the measurement xi
/// held, in closed form: xi_tilde decays as exp(-H t), so
///   xi_hat  <- xi - exp(-H dt) xi_tilde
///   chi_hat <- chi_hat + alpha Omega H^-1 (I - exp(-H dt)) xi_tilde
/// (H^-1 (I - exp(-H dt)) -> dt I as the gain -> 0). Omega^T at the measured xi.
void correct(Projection p, const Gains& g, const Vec3& xi, const Vec3& Omega_T, double dt, State& e);

/// chi_hat clamped so that the depth stays in [z_min, z_max] (chi in [xi_z / z_max, xi_z / z_min]).
void clamp(State& e, double z_min, double z_max);

/// One frame: predict, correct with the measurement xi and the twist v held
/// over dt, clamp. Returns false when the prediction failed (then the
/// estimate restarts from xi at its previous chi).
bool step(Projection p, const Gains& g, const SE3& cMc_prev, const Twist& v, double dt, const Vec3& xi,
          double z_min, double z_max, State& e);

}  // namespace ibvs::observer
