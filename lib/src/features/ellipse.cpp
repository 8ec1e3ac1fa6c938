#include "ibvs/features/ellipse.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <limits>

namespace ibvs::ellipse {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// sample()'s in-plane orthonormal basis: e1 = n x a / |n x a| with a the axis of
/// n's smallest |component| (first on ties), e2 = n x e1.
void basis(const Vec3& N, Vec3& e1, Vec3& e2) {
  const Vec3 n = N.normalized();
  int i = 0;
  if (std::fabs(n[1]) < std::fabs(n[i])) i = 1;
  if (std::fabs(n[2]) < std::fabs(n[i])) i = 2;
  e1 = n.cross(Vec3::Unit(i)).normalized();
  e2 = n.cross(e1);
}
}  // namespace

Circle change_frame(const SE3& cMo, const Circle& o) {
  // vpCircle::changeFrame's order of operations (t + R X0, summed left to right):
  // an edge-on circle's features amplify the last bit of N and X0.
  const Mat3& R = cMo.rotation();
  const Vec3& t = cMo.translation();
  Circle c;
  for (int i = 0; i < 3; ++i) {
    c.N[i] = R(i, 0) * o.N[0] + R(i, 1) * o.N[1] + R(i, 2) * o.N[2];
    c.X0[i] = t[i] + R(i, 0) * o.X0[0] + R(i, 1) * o.X0[1] + R(i, 2) * o.X0[2];
  }
  c.R = o.R;
  return c;
}

Vec6 conic(const Circle& c) {
  const double X0 = c.X0[0], Y0 = c.X0[1], Z0 = c.X0[2], r = c.R;
  const double s = X0 * X0 + Y0 * Y0 + Z0 * Z0 - r * r;
  const double det = c.N[0] * X0 + c.N[1] * Y0 + c.N[2] * Z0;
  const double A = c.N[0] / det, B = c.N[1] / det, C = c.N[2] / det;
  Vec6 K;
  K << 1 - 2 * A * X0 + A * A * s, 1 - 2 * B * Y0 + B * B * s, -A * Y0 - B * X0 + A * B * s,
      -C * X0 - A * Z0 + A * C * s, -C * Y0 - B * Z0 + B * C * s, 1 - 2 * C * Z0 + C * C * s;
  return K;
}

Vec5 from_conic(const Vec6& K) {
  const double det = K[2] * K[2] - K[0] * K[1];
  if (!(det < 0)) return Vec5::Constant(kNaN);  // not an ellipse
  const double xc = (K[1] * K[3] - K[2] * K[4]) / det;
  const double yc = (K[0] * K[4] - K[2] * K[3]) / det;
  const double c = std::sqrt((K[0] - K[1]) * (K[0] - K[1]) + 4 * K[2] * K[2]);
  const double s = 2 * (K[0] * xc * xc + 2 * K[2] * xc * yc + K[1] * yc * yc - K[5]);
  // A: semi-axis along slope E; B along -1/E (ViSP's branches, kept for
  // bitwise-close agreement; every branch gives the same n_ij).
  double A, B, E;
  if (std::fabs(K[2]) < std::numeric_limits<double>::epsilon()) {
    E = 0.0;
    if (K[0] > K[1]) {
      A = std::sqrt(s / (K[0] + K[1] + c));
      B = std::sqrt(s / (K[0] + K[1] - c));
    } else {
      A = std::sqrt(s / (K[0] + K[1] - c));
      B = std::sqrt(s / (K[0] + K[1] + c));
    }
  } else {
    E = (K[1] - K[0] + c) / (2 * K[2]);
    if (std::fabs(E) > 1.0) {
      A = std::sqrt(s / (K[0] + K[1] + c));
      B = std::sqrt(s / (K[0] + K[1] - c));
    } else {
      A = std::sqrt(s / (K[0] + K[1] - c));
      B = std::sqrt(s / (K[0] + K[1] + c));
      E = -1.0 / E;
    }
  }
  const double q = 4 * (1.0 + E * E);
  Vec5 out;
  out << xc, yc, (A * A + (B * E) * (B * E)) / q, (A * A - B * B) * E / q, (B * B + (A * E) * (A * E)) / q;
  return out;
}

Vec5 project(const Circle& c) {
  const Vec6 K = conic(c);
  if (!(std::fabs(K[2] * K[2] - K[0] * K[1]) >= 1e-8)) return Vec5::Constant(kNaN);  // ViSP: "division par 0"
  return from_conic(K);
}

Vec3 feature_plane(const Circle& c) {
  const double d = c.N[0] * c.X0[0] + c.N[1] * c.X0[1] + c.N[2] * c.X0[2];
  return {c.N[0] / d, c.N[1] / d, c.N[2] / d};
}

Mat56 interaction(const Vec5& s, const Vec3& ABC) {
  const double xc = s[0], yc = s[1], n20 = s[2], n11 = s[3], n02 = s[4];
  const double A = ABC[0], B = ABC[1], C = ABC[2];
  const double iz = A * xc + B * yc + C;
  Mat56 L;
  L << -iz, 0, xc * iz + 4.0 * (A * n20 + B * n11), xc * yc + 4.0 * n11, -1 - xc * xc - 4.0 * n20, yc,  //
      0, -iz, yc * iz + 4.0 * (A * n11 + B * n02), 1 + yc * yc + 4.0 * n02, -xc * yc - 4.0 * n11, -xc,  //
      -2.0 * (A * n20 + B * n11), 0, 2 * ((iz + A * xc) * n20 + B * xc * n11), 2 * (yc * n20 + xc * n11), -4 * n20 * xc,
      2 * n11,  //
      -A * n11 - B * n02, -A * n20 - B * n11, A * yc * n20 + (3 * iz - C) * n11 + B * xc * n02, 3 * yc * n11 + xc * n02,
      -yc * n20 - 3 * xc * n11, n02 - n20,  //
      0, -2 * (A * n11 + B * n02), 2 * ((iz + B * yc) * n02 + A * yc * n11), 4 * yc * n02, -2 * (yc * n11 + xc * n02),
      -2 * n11;
  return L;
}

namespace {
/// Calls at(k, X_k) for the K points of sample(c, ., phase).
template <class F>
void for_each_sample(const Circle& c, Eigen::Index K, double phase, F at) {
  Vec3 e1, e2;
  basis(c.N, e1, e2);
  for (Eigen::Index k = 0; k < K; ++k) {
    const double f = phase + 2 * M_PI * double(k) / double(K);
    at(k, Vec3(c.X0 + c.R * (std::cos(f) * e1 + std::sin(f) * e2)));
  }
}
}  // namespace

void sample(const Circle& c, Eigen::Ref<Points3> X, double phase) {
  for_each_sample(c, X.cols(), phase, [&](Eigen::Index k, const Vec3& P) { X.col(k) = P; });
}

void sample_image(const Circle& c, Eigen::Ref<Points2> p, double phase) {
  for_each_sample(c, p.cols(), phase, [&](Eigen::Index k, const Vec3& P) { p.col(k) = P.head<2>() / P.z(); });
}

Vec6 fit_conic(const Eigen::Ref<const Points2>& p) {
  const Eigen::Index K = p.cols();
  if (K < 5) return Vec6::Constant(kNaN);
  // Whitening: mean and covariance, u = L^-1 (x - m).
  Vec2 m = Vec2::Zero();
  for (Eigen::Index k = 0; k < K; ++k) m += p.col(k);
  m /= double(K);
  Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
  for (Eigen::Index k = 0; k < K; ++k) {
    const Vec2 d = p.col(k) - m;
    S += d * d.transpose();
  }
  S /= double(K);
  const Eigen::LLT<Eigen::Matrix2d> llt(S);
  if (llt.info() != Eigen::Success || !(S(0, 0) > 0)) return Vec6::Constant(kNaN);
  const Eigen::Matrix2d Li = llt.matrixL().solve(Eigen::Matrix2d::Identity());
  if (!Li.allFinite()) return Vec6::Constant(kNaN);
  // Rows (u^2, uv, v^2, u, v, 1) folded one by one into the triangular R by Givens rotations.
  Mat6 R = Mat6::Zero();
  for (Eigen::Index k = 0; k < K; ++k) {
    const Vec2 u = Li * (p.col(k) - m);
    Vec6 w;
    w << u.x() * u.x(), u.x() * u.y(), u.y() * u.y(), u.x(), u.y(), 1.0;
    for (int j = 0; j < 6; ++j) {
      if (w[j] == 0) continue;
      const double r = std::hypot(R(j, j), w[j]);
      const double c = R(j, j) / r, s = w[j] / r;
      for (int i = j; i < 6; ++i) {
        const double t = c * R(j, i) + s * w[i];
        w[i] = -s * R(j, i) + c * w[i];
        R(j, i) = t;
      }
    }
  }
  const Eigen::JacobiSVD<Mat6, Eigen::NoQRPreconditioner> svd(R, Eigen::ComputeFullV);
  const Vec6 a = svd.matrixV().col(5);
  // Back to x: Q = H^T Q' H with [u; 1] = H [x; 1], H = [Li, -Li m; 0, 1].
  Mat3 Qu;
  Qu << a[0], a[1] / 2, a[3] / 2,  //
      a[1] / 2, a[2], a[4] / 2,    //
      a[3] / 2, a[4] / 2, a[5];
  Mat3 H = Mat3::Identity();
  H.topLeftCorner<2, 2>() = Li;
  H.topRightCorner<2, 1>() = -Li * m;
  const Mat3 Q = H.transpose() * Qu * H;
  Vec6 Kc;
  Kc << Q(0, 0), Q(1, 1), Q(0, 1), Q(0, 2), Q(1, 2), Q(2, 2);
  const double tr = Kc[0] + Kc[1];
  if (tr != 0) Kc *= 2.0 / tr;
  return Kc;
}

Vec5 fit(const Eigen::Ref<const Points2>& p) { return from_conic(fit_conic(p)); }

}  // namespace ibvs::ellipse
