#pragma once
// Straight-line features s = (rho, theta) as ViSP 3.5.0 defines them
// (vpLine, vpFeatureLine, vpFeatureBuilder): the image line is
// x cos(theta) + y sin(theta) = rho in normalized coordinates.
// A 3-D line is held as two planes A X + B Y + C Z + D = 0 (camera frame).
#include "ibvs/geometry/se3.hpp"
#include "ibvs/types.hpp"

namespace ibvs::line {

/// Two planes P = (A, B, C, D) whose intersection is the line (ViSP's cP / oP).
struct Planes {
  Vec4 P1, P2;
};

/// vpLine::changeFrame's normal form of the same line, from camera-frame planes:
/// P1 through the origin (the interpretation plane), N1 = N2 D1 - N1 D2 normalized,
/// D1 = 0; P2 with unit normal N2' = (N1 x N2) x N1' (orthogonal to P1, pointing
/// from the origin to the line's nearest point), D2' = D2 / (N2 . N2') and D2' < 0;
/// N2, D2 are the input P1's when |D2| < |D1|. The sign of P1, hence the (rho, theta)
/// branch, follows the input order and signs. NaN when the line meets the origin.
Planes canonical(const Planes& cP);

/// vpLine::changeFrame(cMo): oP (object frame) moved to the camera frame,
/// N_c = R N_o, D_c = D_o - N_c . t, then canonical().
Planes change_frame(const SE3& cMo, const Planes& oP);

/// vpLine::projection: with a = A2 D1 - A1 D2, b = B2 D1 - B1 D2, c = C2 D1 - C1 D2,
/// rho = -c / sqrt(a^2 + b^2), theta = atan2(b, a) in (-pi, pi]. Unchanged by
/// canonical(). NaN where ViSP throws (a^2 + b^2 <= 1e-8: the image is a point;
/// ViSP tests the planes it holds, i.e. canonical ones).
Vec2 project(const Planes& cP);

/// The plane vpFeatureBuilder::create(vpFeatureLine&, const vpLine&) passes to
/// setABCD: P1 if |D1| > |D2|, else P2 (always P2 for canonical planes).
Vec4 feature_plane(const Planes& cP);

/// vpFeatureLine::interaction (Chaumette 1990; Espiau, Chaumette, Rives 1992):
/// with lambda_rho = (C + rho (A cos + B sin)) / D, lambda_theta = (A sin - B cos) / D,
///   L_rho   = [ lr c, lr s, -rho lr, s (1 + rho^2), -c (1 + rho^2), 0 ],
///   L_theta = [ lt c, lt s, -rho lt, -rho c, -rho s, -1 ].
/// Any plane through the line with D != 0 gives the same matrix (on the image
/// line, 1/Z = -(A x + B y + C)/D is fixed by the line). NaN where ViSP
/// throws (|D| < 1e-6).
Mat26 interaction(double rho, double theta, const Vec4& ABCD);

/// Deterministic planes of the line through P != Q (camera frame), already in
/// canonical()'s normal form: P1 = (n1, 0), n1 = P x Q / |P x Q| (interpretation
/// plane; its sign, so the image normal (cos theta, sin theta), is q - p turned
/// by +90 deg for Z > 0); P2 = (n2, D2), n2 = u x n1 with u = (Q - P)/|Q - P|, the
/// plane orthogonal to P1 (best conditioned intersection), D2 = -n2 . (P + Q)/2,
/// sign flipped so D2 < 0. NaN when the line meets the origin.
Planes from_points(const Vec3& P, const Vec3& Q);

/// Measured (rho, theta) of the image line through normalized points p != q,
/// on the branch nearest ref = (rho_ref, theta_ref): the unit normal n = +-(q - p)
/// turned by 90 deg with n . (cos theta_ref, sin theta_ref) >= 0 (ties: rho nearer
/// rho_ref), theta = theta_ref + the angle from the reference normal to n (so
/// |theta - theta_ref| <= pi/2, no 2 pi jumps), rho = n . (p + q)/2. NaN if p == q.
Vec2 measure(const Vec2& p, const Vec2& q, const Vec2& ref);

/// vpFeatureLine::error: (rho - rho*, theta - theta*) with the angle brought
/// into [-pi, pi] by adding / subtracting 2 pi (ViSP's while loops; +-pi kept).
Vec2 error(const Vec2& s, const Vec2& s_star);

}  // namespace ibvs::line
