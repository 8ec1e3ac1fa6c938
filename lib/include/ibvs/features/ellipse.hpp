#pragma once
// Ellipse features s = (xc, yc, n20, n11, n02) of the image of a 3-D circle, as
// ViSP 3.5.0 defines them (vpCircle, vpFeatureEllipse, vpFeatureBuilder):
// (xc, yc) the ellipse's centre (not the image of the circle's centre) and
// n_ij = mu_ij / a its centred second-order moments divided by its area, in
// normalized coordinates (ViSP >= 3.4; ViSP <= 3.3 used 4 n_ij). A semi-axis
// pair (a, b) at angle phi gives n20 = (a^2 cos^2 + b^2 sin^2)/4,
// n11 = (a^2 - b^2) sin cos / 4, n02 = (a^2 sin^2 + b^2 cos^2)/4.
#include <Eigen/Core>

#include "ibvs/geometry/se3.hpp"
#include "ibvs/types.hpp"

namespace ibvs {


namespace ellipse {

/// ViSP's cP: the circle of centre X0 and radius R in the plane N . (X - X0) = 0
/// (camera frame). N need not be unit: ViSP never normalizes it.
struct Circle {
  Vec3 N;
  Vec3 X0;
  double R;
};

/// vpCircle::changeFrame(cMo): N_c = R N_o, X0_c = R X0_o + t, radius unchanged.
Circle change_frame(const SE3& cMo, const Circle& o);

/// The image conic K0 x^2 + K1 y^2 + 2 K2 xy + 2 K3 x + 2 K4 y + K5 = 0 as
/// vpCircle::projection forms it: with (A, B, C) = N / (N . X0) and
/// s = |X0|^2 - R^2 (the cone through the origin and the circle),
/// K = (1 - 2 A X0 + A^2 s, 1 - 2 B Y0 + B^2 s, -A Y0 - B X0 + A B s,
///      -C X0 - A Z0 + A C s, -C Y0 - B Z0 + B C s, 1 - 2 C Z0 + C^2 s).
Vec6 conic(const Circle& c);

/// vpCircle::projection's conversion of a conic K (layout above, any scale and
/// sign) to (xc, yc, n20, n11, n02): centre, semi-axes A, B along slopes E and
/// -1/E (Chaumette's thesis, 1990, eq. 2.72, divided by 4):
/// n20 = (A^2 + B^2 E^2) / (4 (1 + E^2)), n11 = (A^2 - B^2) E / (4 (1 + E^2)),
/// n02 = (B^2 + A^2 E^2) / (4 (1 + E^2)). NaN unless K is a real ellipse.
Vec5 from_conic(const Vec6& K);

/// vpCircle::projection: from_conic(conic(c)); NaN where ViSP throws
/// (|K2^2 - K0 K1| < 1e-8 on conic()'s scale).
Vec5 project(const Circle& c);

/// The plane vpFeatureBuilder::create(vpFeatureEllipse&, const vpCircle&) passes
/// to setABC: 1/Z = A x + B y + C on the circle's plane, (A, B, C) = N / (N . X0).
Vec3 feature_plane(const Circle& c);

/// vpFeatureEllipse::interaction (Chaumette 2004, TRO, eqs. 14 and 26, planar
/// object 1/Z = A x + B y + C), rows xc, yc, n20, n11, n02; with 1/Zc = A xc + B yc + C:
///  xc : -1/Zc, 0, xc/Zc + 4 (A n20 + B n11), xc yc + 4 n11, -1 - xc^2 - 4 n20, yc
///  yc : 0, -1/Zc, yc/Zc + 4 (A n11 + B n02), 1 + yc^2 + 4 n02, -xc yc - 4 n11, -xc
///  n20: -2 (A n20 + B n11), 0, 2 ((1/Zc + A xc) n20 + B xc n11), 2 (yc n20 + xc n11), -4 n20 xc, 2 n11
///  n11: -A n11 - B n02, -A n20 - B n11, A yc n20 + (3/Zc - C) n11 + B xc n02,
///       3 yc n11 + xc n02, -yc n20 - 3 xc n11, n02 - n20
///  n02: 0, -2 (A n11 + B n02), 2 ((1/Zc + B yc) n02 + A yc n11), 4 yc n02, -2 (yc n11 + xc n02), -2 n11
Mat56 interaction(const Vec5& s, const Vec3& ABC);

/// vpFeatureEllipse::error: s - s*, no wrapping.
inline Vec5 error(const Vec5& s, const Vec5& s_star) { return s - s_star; }

/// Fills the columns of X with K = X.cols() points of the circle, evenly spaced
/// in angle: X_k = X0 + R (cos f e1 + sin f e2), f = phase + 2 pi k / K, where
/// n = N/|N|, e1 = n x a / |n x a| with a the axis of n's smallest |component|
/// (first on ties), e2 = n x e1.
void sample(const Circle& c, Eigen::Ref<Points3> X, double phase = 0);

/// Their normalized images (X/Z, Y/Z), one per column of p.
void sample_image(const Circle& c, Eigen::Ref<Points2> p, double phase = 0);

/// Algebraic least-squares conic through K >= 5 image points (columns of p):
/// the points are whitened first (u = L^-1 (x - m), m their mean, L L^T their
/// covariance; an affine map, so conics map to conics exactly and any ellipse
/// becomes about a circle of radius sqrt 2), the K x 6 design matrix of
/// (u^2, uv, v^2, u, v, 1) is reduced by Givens rotations to its 6x6 triangular
/// factor R (no normal equations: the error grows with cond(R), not its square),
/// the coefficients are R's smallest right singular vector (minimizing
/// sum f(u_k)^2 with |coefficients| = 1), mapped back to x and returned in
/// conic()'s layout scaled to K0 + K1 = 2. Exact, up to rounding, when the points
/// lie on a conic. NaN for K < 5 or collinear points. Allocates nothing.
Vec6 fit_conic(const Eigen::Ref<const Points2>& p);

/// from_conic(fit_conic(p)): the measured (xc, yc, n20, n11, n02).
Vec5 fit(const Eigen::Ref<const Points2>& p);

}  // namespace ellipse
}  // namespace ibvs
