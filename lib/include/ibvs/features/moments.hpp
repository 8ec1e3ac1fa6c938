#pragma once
// Image-moment features of a discrete planar set of image points, as ViSP 3.5
// computes them for vpMomentObject::DISCRETE with vpMomentCommon and
// vpFeatureMomentCommon, in the selection of its example
// example/moments/points/servoMomentPoints.cpp:
//   s = (xn, yn, an, c4, c6, alpha)
// (Tahri & Chaumette, "Point-based and region-based image moments for visual
// servoing of planar objects", IEEE T-RO 21(6), 2005; ViSP's doc: "Tahri05z").
//
// Conventions, all ViSP's:
// - m_ij = sum_k x_k^i y_k^j over the N points (not divided by N), so m00 = N;
// - mu_ij the centred moments, computed from the m_kl by binomial expansion
//   (vpMomentCentered), n_ij = mu_ij / m00;
// - for discrete points the "area" is a = mu20 + mu02, not m00 (vpMomentArea,
//   vpMomentAreaNormalized, vpMomentCInvariant, vpMomentCommon::getSurface);
// - the plane of the points is 1/Z = A x + B y + C in the camera frame.
#include "ibvs/types.hpp"

namespace ibvs::moments {

/// Highest order i + j of the moments kept. The six features need orders <= 3
/// and ViSP's interaction rows of the order-3 centred moments need order 4;
/// 5 is vpMomentCInvariant's minimum (ViSP's example allocates 6, whose extra
/// moments enter only the unselected invariants c7..c10).
inline constexpr int kOrder = 5;
/// Moments M(i, j) for i + j <= kOrder; entries with i + j > kOrder are 0.
using Moments = Eigen::Matrix<double, kOrder + 1, kOrder + 1>;
using Row6 = Eigen::Matrix<double, 1, 6>;

/// Index of each feature in s and in the rows of L (servoMomentPoints' order:
/// vpFeatureMomentGravityCenterNormalized, vpFeatureMomentAreaNormalized,
/// vpFeatureMomentCInvariant with selectC4() | selectC6(), vpFeatureMomentAlpha).
enum Feature : int { kXn = 0, kYn = 1, kAn = 2, kC4 = 3, kC6 = 4, kAlpha = 5 };
/// Which entries of s are angles: only alpha, whose error ViSP wraps
/// (vpFeatureMomentAlpha::error); the others are plain differences.
inline constexpr bool kIsAngle[6] = {false, false, false, false, false, true};

/// The plane of the object in the camera frame as 1/Z = A x + B y + C.
struct Plane {
  double A = 0, B = 0, C = 1;
};

/// What the features are normalized by: vpMomentCommon's constructor
/// arguments (dstSurface, ref, refAlpha, dstZ), as servoMomentPoints passes
/// them from the desired image (vpMomentCommon::getSurface, getMu3, getAlpha
/// of the desired discrete object, and the desired depth).
struct Reference {
  double a = 1;             ///< a* = mu20* + mu02* of the desired points (getSurface, DISCRETE)
  double Z = 1;             ///< Z*: ViSP's example passes cdMo's z (the desired plane is 1/Z = 1/Z*)
  Vec4 mu3 = Vec4::Zero();  ///< (mu30*, mu21*, mu12*, mu03*), getMu3's order
  double alpha = 0;         ///< alpha* = 0.5 atan2(2 mu11*, mu20* - mu02*) in [-pi/2, pi/2] (getAlpha)
  /// vpMomentAlpha's threshold: the reference is "symmetric" (alpha kept in
  /// [-pi/2, pi/2], no sign disambiguation) when every |mu3*| <= tol; the
  /// same absolute threshold decides which rotated mu3 take part in the test.
  double tol = 1e-6;

  /// The reference of the desired points s* = (x0, y0, x1, y1, ...) at depth Z*.
  static Reference of_desired(const Eigen::Ref<const VecX>& s_desired, double Z_desired);
};

/// Raw moments m_ij = sum_k x_k^i y_k^j of s = (x0, y0, x1, y1, ...)
/// (vpMomentObject::fromVector, DISCRETE).
Moments raw(const Eigen::Ref<const VecX>& s);
/// Centred moments mu_ij = sum_{k<=i, l<=j} C(i,k) C(j,l) (-xg)^(i-k) (-yg)^(j-l) m_kl,
/// xg = m10/m00, yg = m01/m00 (vpMomentCentered::compute).
Moments centred(const Moments& m);

/// Rotated third-order centred moments (mu30', mu21', mu12', mu03') of the
/// points x' = cos(t) x + sin(t) y, y' = -sin(t) x + cos(t) y, i.e. the set
/// turned by -t (what vpMomentAlpha compares with the reference's mu3).
Vec4 rotated_mu3(const Moments& mu, double t);

/// The 6 features (xn, yn, an, c4, c6, alpha) of the image points s, ViSP's
/// vpMomentCommon values:
///   an = Z* sqrt(a*/a), xn = an xg, yn = an yg (vpMomentAreaNormalized,
///   vpMomentGravityCenterNormalized); c4 = I7/I6, c6 = I9/I6 (vpMomentCInvariant
///   values[3], [5]: ratios of third-order invariants of Tahri05z, so NaN when
///   every mu3 vanishes, e.g. for a centrally symmetric set); alpha = 0.5 atan2(2 mu11, mu20 - mu02),
///   moved by +-pi into [-pi, pi] when the set turned back by alpha - alpha*
///   has a third-order moment of the opposite sign to the reference's
///   (vpMomentAlpha, non-reference mode).
Vec6 features(const Eigen::Ref<const VecX>& s, const Reference& ref);
/// The same from precomputed raw moments m = raw(s).
Vec6 features_from(const Moments& m, const Reference& ref);

/// Their 6x6 interaction matrix ds/dt = L v, ViSP's closed forms for
/// DISCRETE objects (vpFeatureMomentCentered without
/// VISP_MOMENTS_COMBINE_MATRICES, the default, with delta = 0, epsilon = 1;
/// vpFeatureMomentGravityCenterNormalized, vpFeatureMomentAreaNormalized,
/// vpFeatureMomentCInvariant rows 3 and 5, vpFeatureMomentAlpha with
/// beta = 2), at the points s with the plane p. For discrete points these
/// are the exact derivatives: they equal interaction_exact to rounding and
/// numeric differentiation (tests/unit/test_moments.cpp). Well conditioned
/// only while I6 is not near 0 (|c4|, |c6| moderate).
Mat6 interaction(const Eigen::Ref<const VecX>& s, const Plane& p, const Reference& ref);
Mat6 interaction_from(const Moments& m, const Plane& p, const Reference& ref);

/// The same matrix by the chain rule through the points' own interaction
/// matrices (interaction_matrix(x_k, y_k, Z_k), 1/Z_k = A x_k + B y_k + C):
/// d mu_ij/dt = sum_k i u^(i-1) v^j (dx_k - dxg) + j u^i v^(j-1) (dy_k - dyg),
/// u = x_k - xg, v = y_k - yg, then forward-mode derivatives of the features
/// as functions of (xg, yg, mu_ij). Independent of ViSP's closed forms.
Mat6 interaction_exact(const Eigen::Ref<const VecX>& s, const Plane& p, const Reference& ref);

/// Wraps an angle difference like vpFeatureMomentAlpha::error: one 2 pi
/// step, to [-pi, pi] for inputs in (-3 pi, 3 pi).
inline double wrap_alpha(double e) {
  constexpr double pi = 3.14159265358979323846;
  if (e < -pi) e += 2 * pi;
  if (e > pi) e -= 2 * pi;
  return e;
}

/// e = s - s* (vpServo::computeError), alpha's entry wrapped by wrap_alpha.
inline Vec6 error(const Vec6& s, const Vec6& s_star) {
  Vec6 e = s - s_star;
  e[kAlpha] = wrap_alpha(e[kAlpha]);
  return e;
}

}  // namespace ibvs::moments
