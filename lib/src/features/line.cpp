#include "ibvs/features/line.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "ibvs/features/angle.hpp"

namespace ibvs::line {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

Planes canonical(const Planes& cP) {
  // vpLine::changeFrame after the frame change, operation for operation.
  const double A1 = cP.P1[0], B1 = cP.P1[1], C1 = cP.P1[2], D1 = cP.P1[3];
  double A2 = cP.P2[0], B2 = cP.P2[1], C2 = cP.P2[2], D2 = cP.P2[3];
  // Direction u = N1 x N2.
  const double ua = B1 * C2 - C1 * B2, ub = C1 * A2 - A1 * C2, uc = A1 * B2 - B1 * A2;
  // D1 = 0: the plane D1 P2 - D2 P1 holds the line and the origin.
  double a = A2 * D1 - A1 * D2, b = B2 * D1 - B1 * D2, c = C2 * D1 - C1 * D2;
  if (std::fabs(D2) < std::fabs(D1)) A2 = A1, B2 = B1, C2 = C1, D2 = D1;  // keep D2 != 0
  double k = 1.0 / std::sqrt(a * a + b * b + c * c);
  const double a1 = a * k, b1 = b * k, c1 = c * k;
  // N2' = u x N1', unit; D2' = D2 / (N2 . N2').
  a = ub * c1 - uc * b1, b = uc * a1 - ua * c1, c = ua * b1 - ub * a1;
  k = 1.0 / std::sqrt(a * a + b * b + c * c);
  a *= k, b *= k, c *= k;
  D2 /= (A2 * a + B2 * b + C2 * c);
  // ViSP's "D2 < 0" constraint; it already holds in exact arithmetic (before
  // normalization, N2' . X0 = |D1 N2 - D2 N1|^2 >= 0 at the line's nearest point X0).
  if (D2 > 0) a = -a, b = -b, c = -c, D2 = -D2;
  Planes out;
  out.P1 << a1, b1, c1, 0;
  out.P2 << a, b, c, D2;
  return out;
}

Planes change_frame(const SE3& cMo, const Planes& oP) {
  const Mat3& R = cMo.rotation();
  const Vec3& t = cMo.translation();
  auto to_camera = [&](const Vec4& o) {
    const double A = R(0, 0) * o[0] + R(0, 1) * o[1] + R(0, 2) * o[2];
    const double B = R(1, 0) * o[0] + R(1, 1) * o[1] + R(1, 2) * o[2];
    const double C = R(2, 0) * o[0] + R(2, 1) * o[1] + R(2, 2) * o[2];
    return Vec4(A, B, C, o[3] - (t[0] * A + t[1] * B + t[2] * C));
  };
  const Planes cP{to_camera(oP.P1), to_camera(oP.P2)};
  return canonical(cP);
}

Vec2 project(const Planes& cP) {
  const Vec4 &P1 = cP.P1, &P2 = cP.P2;
  const double a = P2[0] * P1[3] - P1[0] * P2[3];
  const double b = P2[1] * P1[3] - P1[1] * P2[3];
  const double c = P2[2] * P1[3] - P1[2] * P2[3];
  double s = a * a + b * b;
  if (!(s > 1e-8)) return {kNaN, kNaN};  // ViSP: "the image of the straight line is a point"
  s = 1.0 / std::sqrt(s);
  return {-c * s, std::atan2(b, a)};
}

Vec4 feature_plane(const Planes& cP) { return std::fabs(cP.P1[3]) > std::fabs(cP.P2[3]) ? cP.P1 : cP.P2; }

Mat26 interaction(double rho, double theta, const Vec4& ABCD) {
  const double A = ABCD[0], B = ABCD[1], C = ABCD[2], D = ABCD[3];
  if (!(std::fabs(D) >= 1e-6)) return Mat26::Constant(kNaN);
  const double co = std::cos(theta), si = std::sin(theta);
  const double lt = (A * si - B * co) / D;
  const double lr = (C + rho * A * co + rho * B * si) / D;
  const double r2 = 1.0 + rho * rho;
  Mat26 L;
  L << co * lr, si * lr, -rho * lr, si * r2, -co * r2, 0.0,  //
      co * lt, si * lt, -rho * lt, -rho * co, -rho * si, -1.0;
  return L;
}

Planes from_points(const Vec3& P, const Vec3& Q) {
  Vec3 n1 = P.cross(Q);
  const double m = n1.norm();
  const Vec3 d = Q - P;
  const double l = d.norm();
  if (!(m > 0) || !(l > 0)) return {Vec4::Constant(kNaN), Vec4::Constant(kNaN)};
  n1 /= m;
  Vec3 n2 = (d / l).cross(n1);
  n2.normalize();  // unit already up to rounding
  double D2 = -0.5 * n2.dot(P + Q);
  if (D2 > 0) n2 = -n2, D2 = -D2;
  Planes out;
  out.P1 << n1, 0;
  out.P2 << n2, D2;
  return out;
}

Vec2 measure(const Vec2& p, const Vec2& q, const Vec2& ref) {
  const Vec2 d = q - p;
  const double l = d.norm();
  if (!(l > 0)) return {kNaN, kNaN};
  Vec2 n(-d.y() / l, d.x() / l);
  const Vec2 nr(std::cos(ref[1]), std::sin(ref[1]));
  double rho = 0.5 * n.dot(p + q);
  const double dot = n.dot(nr);
  if (dot < 0 || (dot == 0 && std::fabs(-rho - ref[0]) < std::fabs(rho - ref[0]))) n = -n, rho = -rho;
  const double delta = std::atan2(nr.x() * n.y() - nr.y() * n.x(), n.dot(nr));  // in [-pi/2, pi/2]
  return {rho, ref[1] + delta};
}

Vec2 error(const Vec2& s, const Vec2& s_star) { return {s[0] - s_star[0], angle_difference(s[1], s_star[1])}; }

}  // namespace ibvs::line
