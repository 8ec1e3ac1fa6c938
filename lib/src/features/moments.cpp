#include "ibvs/features/moments.hpp"

#include <cassert>
#include <cmath>
#include <limits>

#include "ibvs/features/interaction.hpp"

namespace ibvs::moments {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Binomial coefficients C(n, k), n <= kOrder.
constexpr double binom(int n, int k) {
  double c = 1;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
  return c;
}

/// A value with its derivative row d/dt = d v (forward-mode chain rule for
/// interaction_exact; the camera twist v is the direction).
struct J {
  double v;
  Row6 d;
};
J operator+(const J& a, const J& b) { return {a.v + b.v, a.d + b.d}; }
J operator-(const J& a, const J& b) { return {a.v - b.v, a.d - b.d}; }
J operator-(const J& a) { return {-a.v, -a.d}; }
J operator*(const J& a, const J& b) { return {a.v * b.v, a.d * b.v + a.v * b.d}; }
J operator*(double k, const J& a) { return {k * a.v, k * a.d}; }
J operator/(const J& a, const J& b) { return {a.v / b.v, (a.d * b.v - a.v * b.d) / (b.v * b.v)}; }
J operator/(double k, const J& b) { return {k / b.v, (-k / (b.v * b.v)) * b.d}; }
J sqrt(const J& a) {
  const double r = std::sqrt(a.v);
  return {r, a.d / (2 * r)};
}
/// d atan2(y, x) = (x dy - y dx) / (x^2 + y^2).
J atan2(const J& y, const J& x) { return {std::atan2(y.v, x.v), (x.v * y.d - y.v * x.d) / (x.v * x.v + y.v * y.v)}; }

/// The third-order invariants vpMomentCInvariant calls I6, I7, I9
/// (Tahri05z), polynomials of (mu30, mu21, mu12, mu03).
template <class T>
T inv_I6(const T& m30, const T& m21, const T& m12, const T& m03) {
  const T m12_2 = m12 * m12, m21_2 = m21 * m21;
  return 3 * (m12_2 * m12_2) + 2 * (m30 * m12_2 * m12) + (3 * (m30 * m30) - 6 * (m03 * m21)) * m12_2 -
         6 * (m30 * m21 * (m21 + m03) * m12) + 2 * (m30 * m30 * m03 * m03) + 2 * (m21_2 * m21 * m03) +
         3 * (m21_2 * m03 * m03) + 3 * (m21_2 * m21_2);
}
template <class T>
T inv_I7(const T& m30, const T& m21, const T& m12, const T& m03) {
  const T m12_2 = m12 * m12, m21_2 = m21 * m21;
  return (3 * m21 + 2 * m03) * m12_2 * m12 + 3 * (m30 * (m03 + 2 * m21) * m12_2) -
         3 * (m21 * (m30 + m03 + m21) * (-m30 + m03 + m21) * m12) +
         m30 * (-(m30 * m30 * m03) - 2 * (m21_2 * m21) - 3 * (m03 * m21_2) + m03 * m03 * m03);
}
template <class T>
T inv_I9(const T& m30, const T& m21, const T& m12, const T& m03) {
  const T w = m03 * m03 + 3 * (m03 * m21) + m30 * (m30 + 3 * m12);
  return w * w;
}

/// (xn, yn, an, c4, c6, alpha before vpMomentAlpha's +-pi) from the centre
/// and the centred moments; T = double for the values, J for their rows.
template <class T>
void core(const T& xg, const T& yg, const T& m20, const T& m11, const T& m02, const T& m30, const T& m21, const T& m12,
          const T& m03, const Reference& ref, T* f) {
  using std::atan2, std::sqrt;           // for T = double; J's own overloads otherwise
  const T a = m20 + m02;                 // discrete "area" (vpMomentArea)
  const T an = ref.Z * sqrt(ref.a / a);  // vpMomentAreaNormalized
  const T I6 = inv_I6(m30, m21, m12, m03);
  f[kXn] = an * xg;  // vpMomentGravityCenterNormalized
  f[kYn] = an * yg;
  f[kAn] = an;
  f[kC4] = inv_I7(m30, m21, m12, m03) / I6;  // vpMomentCInvariant values[3], [5]
  f[kC6] = inv_I9(m30, m21, m12, m03) / I6;
  f[kAlpha] = 0.5 * atan2(2 * m11, m20 - m02);  // vpMomentAlpha
}

/// vpMomentAlpha's disambiguation (non-reference mode): alpha0 in
/// [-pi/2, pi/2] is moved by +-pi when the points turned back by
/// alpha0 - alpha* have a third-order moment whose sign is opposite to the
/// reference's (both above ref.tol in magnitude). Nothing is done when the
/// reference is symmetric (all |mu3*| <= tol).
double disambiguate(double alpha0, const Moments& mu, const Reference& ref) {
  if ((ref.mu3.array().abs() <= ref.tol).all()) return alpha0;
  const Vec4 r = rotated_mu3(mu, alpha0 - ref.alpha);
  bool flip = false;
  double sum = 0;
  for (int i = 0; i < 4; ++i) {
    if (std::abs(r[i]) > ref.tol && std::abs(ref.mu3[i]) > ref.tol && r[i] * ref.mu3[i] < 0) flip = true;
    sum += std::abs(r[i] * ref.mu3[i]);
  }
  if (sum < std::numeric_limits<double>::epsilon()) flip = false;
  if (!flip) return alpha0;
  return alpha0 < 0 ? alpha0 + kPi : alpha0 - kPi;
}

}  // namespace

Moments raw(const Eigen::Ref<const VecX>& s) {
  assert(s.size() % 2 == 0);
  Moments m = Moments::Zero();
  double xp[kOrder + 1], yp[kOrder + 1];
  for (Eigen::Index k = 0; k + 1 < s.size(); k += 2) {
    xp[0] = yp[0] = 1;
    for (int i = 1; i <= kOrder; ++i) xp[i] = xp[i - 1] * s[k], yp[i] = yp[i - 1] * s[k + 1];
    for (int j = 0; j <= kOrder; ++j)
      for (int i = 0; i + j <= kOrder; ++i) m(i, j) += yp[j] * xp[i];
  }
  return m;
}

Moments centred(const Moments& m) {
  const double xg = m(1, 0) / m(0, 0), yg = m(0, 1) / m(0, 0);
  double px[kOrder + 1], py[kOrder + 1];  // (-xg)^n, (-yg)^n
  px[0] = py[0] = 1;
  for (int n = 1; n <= kOrder; ++n) px[n] = -xg * px[n - 1], py[n] = -yg * py[n - 1];
  Moments mu = Moments::Zero();
  for (int j = 0; j <= kOrder; ++j)
    for (int i = 0; i + j <= kOrder; ++i) {
      double sum = 0;
      for (int k = 0; k <= i; ++k)
        for (int l = 0; l <= j; ++l) sum += binom(i, k) * binom(j, l) * px[i - k] * py[j - l] * m(k, l);
      mu(i, j) = sum;
    }
  return mu;
}

Vec4 rotated_mu3(const Moments& mu, double t) {
  // x'^p y'^q = sum_k C(p,k) (c x)^k (s y)^(p-k) * sum_l C(q,l) (-s x)^l (c y)^(q-l).
  const double c = std::cos(t), s = std::sin(t);
  auto pw = [](double b, int n) {
    double r = 1;
    for (int i = 0; i < n; ++i) r *= b;
    return r;
  };
  Vec4 r;
  for (int p = 3; p >= 0; --p) {
    const int q = 3 - p;
    double sum = 0;
    for (int k = 0; k <= p; ++k)
      for (int l = 0; l <= q; ++l)
        sum += binom(p, k) * binom(q, l) * pw(c, k) * pw(s, p - k) * pw(-s, l) * pw(c, q - l) * mu(k + l, 3 - k - l);
    r[3 - p] = sum;
  }
  return r;
}

Reference Reference::of_desired(const Eigen::Ref<const VecX>& s_desired, double Z_desired) {
  const Moments mu = centred(raw(s_desired));
  Reference r;
  r.a = mu(2, 0) + mu(0, 2);
  r.Z = Z_desired;
  r.mu3 << mu(3, 0), mu(2, 1), mu(1, 2), mu(0, 3);
  r.alpha = 0.5 * std::atan2(2 * mu(1, 1), mu(2, 0) - mu(0, 2));  // reference mode: no +-pi
  return r;
}

Vec6 features(const Eigen::Ref<const VecX>& s, const Reference& ref) { return features_from(raw(s), ref); }

Vec6 features_from(const Moments& m, const Reference& ref) {
  const Moments mu = centred(m);
  const double xg = m(1, 0) / m(0, 0), yg = m(0, 1) / m(0, 0);
  double f[6];
  core(xg, yg, mu(2, 0), mu(1, 1), mu(0, 2), mu(3, 0), mu(2, 1), mu(1, 2), mu(0, 3), ref, f);
  f[kAlpha] = disambiguate(f[kAlpha], mu, ref);
  return Vec6(f);
}

Mat6 interaction(const Eigen::Ref<const VecX>& s, const Plane& p, const Reference& ref) {
  return interaction_from(raw(s), p, ref);
}

Mat6 interaction_from(const Moments& m, const Plane& p, const Reference& ref) {
  const Moments mu = centred(m);
  const double A = p.A, B = p.B, C = p.C;
  const double N = m(0, 0), Xg = m(1, 0) / N, Yg = m(0, 1) / N;
  const double n11 = mu(1, 1) / N, n20 = mu(2, 0) / N, n02 = mu(0, 2) / N;
  const double n10 = mu(1, 0) / N, n01 = mu(0, 1) / N, n03 = mu(0, 3) / N;  // n10, n01 ~ 0 (rounding)
  auto M = [&](int i, int j) { return (i < 0 || j < 0) ? 0.0 : mu(i, j); };

  // L of mu_ij, vpFeatureMomentCentered for DISCRETE (delta = 0, epsilon = 1);
  // ViSP's three cases (i = 0, j = 0, both > 0) are this one formula.
  auto Lmu = [&](int i, int j) {
    Row6 L;
    L[0] = -i * A * M(i, j) - i * B * M(i - 1, j + 1);
    L[1] = -j * A * M(i + 1, j - 1) - j * B * M(i, j);
    L[3] = (i + j) * M(i, j + 1) + (i + 2 * j) * Yg * M(i, j) + i * Xg * M(i - 1, j + 1) - i * n11 * M(i - 1, j) -
           j * n02 * M(i, j - 1);
    L[4] = -(i + j) * M(i + 1, j) - (2 * i + j) * Xg * M(i, j) - j * Yg * M(i + 1, j - 1) + i * n20 * M(i - 1, j) +
           j * n11 * M(i, j - 1);
    L[2] = -A * L[4] + B * L[3] + (i + j) * C * M(i, j);
    L[5] = i * M(i - 1, j + 1) - j * M(i + 1, j - 1);
    return L;
  };

  Mat6 L;
  const double a = mu(2, 0) + mu(0, 2);
  const double An = ref.Z * std::sqrt(ref.a / a), Xn = An * Xg, Yn = An * Yg;

  {  // xn, yn: vpFeatureMomentGravityCenterNormalized, DISCRETE branch.
    const double e11 = mu(1, 1) / a, e12 = mu(1, 2) / a, e21 = mu(2, 1) / a, e30 = mu(3, 0) / a;
    const double NA = n20 + n02;
    const double Xnwx = An * e11 * NA + Yn * n10 - Xn * Xg * e11 + Xn * n01 + Xn * n10 * e11 - Xn * e21 +
                        (-Xn * n03 + (Xn * n01 - Yn * Xg) * n02) / NA;
    const double Xnwy = -An * NA + Xn * e12 + Xn * Xg - An + e11 * Xg * Yn - Xn * n01 * e11 - 2 * Xn * n10 + Xn * e30 +
                        n02 * An + (-Xn * Xg + Xn * n10) * n02 / NA;
    const double Ynwx = n02 * An + Yn * n10 * e11 - e11 * Xg * Yn + An - Yn * e21 + Yn * n01 +
                        (-Yn * n03 + (Yn * n01 - Yn * Yg) * n02) / NA;
    const double Ynwy = -An * e11 * NA + Yn * e11 * Yg - Yn * n01 * e11 + Yn * Xg + Yn * e12 + Yn * e30 - Xn * n01 -
                        2 * Yn * n10 + (Yn * n10 - Yn * Xg) * n02 / NA;
    L(kXn, 0) = B * Xn * e11 - Yn * B - An * C - n02 * A * Xn / NA;
    L(kXn, 1) = A * Xn * e11 + n02 * B * Xn / NA;
    L(kXn, 2) = -A * An - A * Xnwy + B * Xnwx;
    L(kXn, 3) = Xnwx;
    L(kXn, 4) = Xnwy;
    L(kXn, 5) = Yn;
    L(kYn, 0) = (Yn - n02 * Yn / NA) * A + Yn * e11 * B;
    L(kYn, 1) = (-Xn + e11 * Yn) * A + (-Yn + n02 * Yn / NA) * B - An * C;
    L(kYn, 2) = -A * Ynwy + (-An + Ynwx) * B;
    L(kYn, 3) = Ynwx;
    L(kYn, 4) = Ynwy;
    L(kYn, 5) = -Xn;
  }
  {  // an: vpFeatureMomentAreaNormalized, DISCRETE branch.
    const double e01 = mu(0, 1) / a, e10 = mu(1, 0) / a, e11 = mu(1, 1) / a, e02 = mu(0, 2) / a;
    const double e20 = mu(2, 0) / a, e12 = mu(1, 2) / a, e21 = mu(2, 1) / a, e03 = mu(0, 3) / a;
    const double e30 = mu(3, 0) / a;
    const double Anwx = (n02 * e01 + n11 * e10 - e03 - e21) * An - Xn * e11 + (-1 - e02) * Yn;
    const double Anwy = (e12 + e30 - n11 * e01 - n20 * e10) * An + (2 - e02) * Xn + Yn * e11;
    L(kAn, 0) = An * A * e20 + An * B * e11;
    L(kAn, 1) = An * A * e11 + An * B * e02;
    L(kAn, 2) = -An * C + B * Anwx - A * Anwy;
    L(kAn, 3) = Anwx;
    L(kAn, 4) = Anwy;
    L(kAn, 5) = 0;
  }
  {  // c4 = I7/I6, c6 = I9/I6: vpFeatureMomentCInvariant rows 3 and 5, from
     // ViSP's LI[6], LI[7], LI[9] (gradients of I6, I7, I9 times L of mu3).
    const double m30 = mu(3, 0), m21 = mu(2, 1), m12 = mu(1, 2), m03 = mu(0, 3);
    const double m30_2 = m30 * m30, m03_2 = m03 * m03, m21_2 = m21 * m21, m12_2 = m12 * m12;
    const double m30_3 = m30_2 * m30, m03_3 = m03_2 * m03, m21_3 = m21_2 * m21, m12_3 = m12_2 * m12;
    const Row6 L30 = Lmu(3, 0), L21 = Lmu(2, 1), L12 = Lmu(1, 2), L03 = Lmu(0, 3);
    const Row6 LI6 = (-6 * m30 * m21 * m12 - 6 * m21 * m12_2 + 6 * m21_2 * m03 + 2 * m21_3 + 4 * m30_2 * m03) * L03 +
                     (-6 * m30 * m21_2 - 6 * m30 * m21 * m03 + 12 * m12_3 + 6 * m30_2 * m12 - 12 * m21 * m12 * m03 +
                      6 * m30 * m12_2) *
                         L12 +
                     (6 * m21 * m03_2 + 6 * m21_2 * m03 - 6 * m30 * m12 * m03 + 12 * m21_3 - 12 * m30 * m21 * m12 -
                      6 * m12_2 * m03) *
                         L21 +
                     (6 * m30 * m12_2 + 2 * m12_3 + 4 * m30 * m03_2 - 6 * m21_2 * m12 - 6 * m21 * m12 * m03) * L30;
    const Row6 LI7 = (-6 * m21_2 * m12 + 3 * m30 * m03_2 - m30_3 - 3 * m30 * m21_2 - 6 * m21 * m12 * m03 +
                      3 * m30 * m12_2 + 2 * m12_3) *
                         L03 +
                     (-3 * m21 * m03_2 + 12 * m30 * m21 * m12 + 6 * m30 * m12 * m03 + 3 * m30_2 * m21 +
                      9 * m21 * m12_2 - 6 * m21_2 * m03 - 3 * m21_3 + 6 * m12_2 * m03) *
                         L12 +
                     (3 * m30_2 * m12 - 9 * m21_2 * m12 - 12 * m21 * m12 * m03 - 6 * m30 * m21 * m03 - 6 * m30 * m21_2 +
                      6 * m30 * m12_2 + 3 * m12_3 - 3 * m12 * m03_2) *
                         L21 +
                     (6 * m21 * m12_2 + 6 * m30 * m21 * m12 - 3 * m30_2 * m03 + 3 * m12_2 * m03 - 3 * m21_2 * m03 -
                      2 * m21_3 + m03_3) *
                         L30;
    const double w = 3 * m03 * m21 + 3 * m30 * m12 + m30_2 + m03_2;
    const Row6 LI9 = (2 * (2 * m03 + 3 * m21)) * w * L03 + 6 * m30 * w * L12 + 6 * m03 * w * L21 +
                     (2 * (2 * m30 + 3 * m12)) * w * L30;
    const double I6 = inv_I6(m30, m21, m12, m03), I7 = inv_I7(m30, m21, m12, m03), I9 = inv_I9(m30, m21, m12, m03);
    L.row(kC4) = (1 / (I6 * I6)) * (I6 * LI7 - I7 * LI6);
    L.row(kC6) = (1 / (I6 * I6)) * (I6 * LI9 - I9 * LI6);
  }
  {  // alpha: vpFeatureMomentAlpha, beta = 2 for DISCRETE.
    const double m11 = mu(1, 1), m20 = mu(2, 0), m02 = mu(0, 2), m12 = mu(1, 2), m21 = mu(2, 1);
    const double m03 = mu(0, 3), m30 = mu(3, 0), beta = 2;
    const double d = (m20 - m02) * (m20 - m02) + 4 * m11 * m11, DA = m20 + m02, DA_2 = DA * DA;
    const double Awx = (beta * (m12 * (m20 - m02) + m11 * (m03 - m21)) + Xg * (m02 * (m20 - m02) - 2 * m11 * m11) +
                        Yg * m11 * (m20 + m02)) /
                       d;
    const double Awy = (beta * (m21 * (m02 - m20) + m11 * (m30 - m12)) + Xg * m11 * (m20 + m02) +
                        Yg * (m20 * (m02 - m20) - 2 * m11 * m11)) /
                       d;
    L(kAlpha, 0) = m11 * DA * A / d + (DA * m02 + 0.5 * d - 0.5 * DA_2) * B / d;
    L(kAlpha, 1) = (DA * m02 - 0.5 * d - 0.5 * DA_2) * A / d - B * m11 * DA / d;
    L(kAlpha, 2) = B * Awx - A * Awy;
    L(kAlpha, 3) = Awx;
    L(kAlpha, 4) = Awy;
    L(kAlpha, 5) = -1;
  }
  return L;
}

Mat6 interaction_exact(const Eigen::Ref<const VecX>& s, const Plane& p, const Reference& ref) {
  const Eigen::Index n = s.size() / 2;
  // Pass 1: the centre and its rows, dxg = mean_k dx_k.
  double xg = 0, yg = 0;
  Row6 Lxg = Row6::Zero(), Lyg = Row6::Zero();
  for (Eigen::Index k = 0; k < n; ++k) {
    const double x = s[2 * k], y = s[2 * k + 1];
    const Mat26 Lk = interaction_matrix(x, y, 1.0 / (p.A * x + p.B * y + p.C));
    xg += x, yg += y;
    Lxg += Lk.row(0), Lyg += Lk.row(1);
  }
  xg /= double(n), yg /= double(n), Lxg /= double(n), Lyg /= double(n);
  // Pass 2: mu_ij = sum_k u^i v^j and
  // dmu_ij = sum_k i u^(i-1) v^j (dx_k - dxg) + j u^i v^(j-1) (dy_k - dyg).
  constexpr int ij[7][2] = {{2, 0}, {1, 1}, {0, 2}, {3, 0}, {2, 1}, {1, 2}, {0, 3}};
  J mu[7];
  for (J& q : mu) q = {0, Row6::Zero()};
  for (Eigen::Index k = 0; k < n; ++k) {
    const double x = s[2 * k], y = s[2 * k + 1];
    const Mat26 Lk = interaction_matrix(x, y, 1.0 / (p.A * x + p.B * y + p.C));
    const Row6 du = Lk.row(0) - Lxg, dv = Lk.row(1) - Lyg;
    const double u = x - xg, v = y - yg;
    const double up[4] = {1, u, u * u, u * u * u}, vp[4] = {1, v, v * v, v * v * v};
    for (int q = 0; q < 7; ++q) {
      const int i = ij[q][0], j = ij[q][1];
      mu[q].v += up[i] * vp[j];
      if (i > 0) mu[q].d += (i * up[i - 1] * vp[j]) * du;
      if (j > 0) mu[q].d += (j * up[i] * vp[j - 1]) * dv;
    }
  }
  J f[6];
  core(J{xg, Lxg}, J{yg, Lyg}, mu[0], mu[1], mu[2], mu[3], mu[4], mu[5], mu[6], ref, f);
  Mat6 L;
  for (int r = 0; r < 6; ++r) L.row(r) = f[r].d;  // alpha's +-pi is piecewise constant
  return L;
}

}  // namespace ibvs::moments
