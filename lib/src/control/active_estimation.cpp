#include "ibvs/control/active_estimation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

namespace ibvs {

namespace {

Mat3 regressor_gram(const Vec2& s) {  // M_i = A_i^T A_i
  Mat23 A;
  A << -1, 0, s.x(), 0, -1, s.y();
  return A.transpose() * A;
}


}  // namespace

double point_excitation(const Vec2& s, const Twist& v) {
  const double ox = s.x() * v[2] - v[0], oy = s.y() * v[2] - v[1];
  return ox * ox + oy * oy;
}

double excitation(const VecX& s, const Twist& v) {
  double m = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < s.size() / 2; ++i) m = std::min(m, point_excitation(s.segment<2>(2 * i), v));
  return s.size() ? m : 0.0;
}

double active_fade(double u_max, double goal) {
  if (!(u_max > goal)) return 0;  // NaN too: no uncertainty, no active term
  return std::min(1.0, (u_max - goal) / goal);
}

Twist active_velocity(const ActiveEstimation& a, const VecX& s, const VecX& u, double fade, const Mat6& P,
                      const Twist& v_task, Twist& dir) {
  if (!a.enabled || fade <= 0) return Twist::Zero();
  const Eigen::Index n = s.size() / 2;
  Mat6 Mbar = Mat6::Zero();
  double wsum = 0;
  for (Eigen::Index i = 0; i < n; ++i) wsum += u[i];
  for (Eigen::Index i = 0; i < n; ++i) {
    const double w = wsum > 0 ? u[i] / wsum : 1.0 / static_cast<double>(n);
    Mbar.topLeftCorner<3, 3>() += w * regressor_gram(s.segment<2>(2 * i));
  }
  const Mat6 Q = P * Mbar * P;
  Eigen::SelfAdjointEigenSolver<Mat6> eig(0.5 * (Q + Q.transpose()));
  const double top = eig.eigenvalues()[5];
  if (top <= 0) return Twist::Zero();
  Twist d = eig.eigenvectors().col(5);  // the largest eigenvalue: most excitation per unit speed

  // Continuity: when eigenvalues tie (a symmetric target gives equal ones for
  // x and y) the solver's choice among them is arbitrary and can swap from one
  // iteration to the next; the previous direction projected on the eigenspace
  // within 10% of the top keeps the motion smooth and loses at most 10% of the rate.
  if (dir.squaredNorm() > 0) {
    Twist pd = Twist::Zero();
    for (int j = 5; j >= 0 && eig.eigenvalues()[j] >= 0.9 * top; --j)
      pd += eig.eigenvectors().col(j).dot(dir) * eig.eigenvectors().col(j);
    if (pd.norm() >= 0.5 * dir.norm()) d = pd.normalized();
  }

  // A sign that persists (the eigenvector's is arbitrary), else the one that
  // adds to the task's own excitation, else a fixed rule.
  double sgn = dir.dot(d);
  if (sgn == 0) sgn = d.dot(Mbar * v_task);
  if (sgn == 0) {
    Eigen::Index j;
    d.head<3>().cwiseAbs().maxCoeff(&j);
    sgn = d[j];
  }
  if (sgn < 0) d = -d;
  dir = d;

  // The smallest s >= 0 with sigma_i^2(v_task + s d) >= target for every
  // point: each sigma_i^2 is a quadratic a s^2 + 2 b s + c in s.
  const double cap = a.max_speed / std::max(d.head<3>().norm(), 1e-12);
  double speed = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Mat3 M = regressor_gram(s.segment<2>(2 * i));
    const Vec3 dt = d.head<3>(), vt = v_task.head<3>();
    const double qa = dt.dot(M * dt), qb = vt.dot(M * dt), qc = vt.dot(M * vt);
    if (qc >= a.target_excitation) continue;
    if (qa <= 0) {
      speed = cap;  // this point cannot be excited along d: go as far as allowed
      continue;
    }
    const double disc = qb * qb + qa * (a.target_excitation - qc);
    speed = std::max(speed, (-qb + std::sqrt(std::max(0.0, disc))) / qa);
  }
  return (fade * std::min(speed, cap)) * d;
}


}  // namespace ibvs
