// Line features (rho, theta) as ViSP 3.5.0 defines them: hand-derived values,
// the interaction matrix against numeric differentiation of the image line
// under a small camera motion, the 2-point construction against a 2-plane
// one, the independence from the plane through the line, the measured line's
// branch and the error's angle wrap.
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <catch2/catch.hpp>
#include <cmath>
#include <utility>

#include "support/expm.hpp"
#include "ibvs/features/line.hpp"
#include "ibvs/geometry/rotation.hpp"
#include "ibvs/random/rng.hpp"

// Draws are sequenced (braced lists, named variables): function arguments are
// evaluated in an unspecified order, so the random cases would differ by compiler.

using namespace ibvs;

namespace {

using LD = long double;
using Vec2L = Eigen::Matrix<LD, 2, 1>;
using Vec3L = Eigen::Matrix<LD, 3, 1>;
using Mat4L = Eigen::Matrix<LD, 4, 4>;

using test::expm_twist;

/// (rho, theta) of the image of the line PQ after the camera moved by exp(v h)
/// (X' = exp(v h)^-1 X), computed from the moved points' images alone: the unit
/// normal of p'q', signed to agree with n0 = (cos theta0, sin theta0), theta =
/// theta0 + its angle from n0, rho = n . p'. No plane and no ViSP formula.
Vec2L moved_line(const Vec3& P, const Vec3& Q, double theta0, const Twist& v, LD h) {
  const Mat4L T = expm_twist(v * double(h));
  const Eigen::Matrix<LD, 3, 3> R = T.topLeftCorner<3, 3>();
  const Vec3L t = T.topRightCorner<3, 1>();
  const Vec3L Pp = R.transpose() * (P.cast<LD>() - t), Qp = R.transpose() * (Q.cast<LD>() - t);
  const Vec2L p = Pp.head<2>() / Pp.z(), q = Qp.head<2>() / Qp.z();
  const Vec2L d = q - p;
  Vec2L n(-d.y(), d.x());
  n /= n.norm();
  const Vec2L n0(std::cos(LD(theta0)), std::sin(LD(theta0)));
  if (n.dot(n0) < 0) n = -n;
  return {n.dot(p), LD(theta0) + std::atan2(n0.x() * n.y() - n0.y() * n.x(), n.dot(n0))};
}

Vec3 random_point(Rng& rng) { return {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0.5, 3)}; }

/// A plane through the line PQ, with unit normal at angle phi about the line
/// (in the basis of the normals orthogonal to it) and scaled by k.
Vec4 plane_through(const Vec3& P, const Vec3& Q, double phi, double k) {
  const Vec3 u = (Q - P).normalized();
  const Vec3 a = u.unitOrthogonal(), b = u.cross(a);
  const Vec3 n = std::cos(phi) * a + std::sin(phi) * b;
  Vec4 pl;
  pl << n, -n.dot(P);
  return k * pl;
}

/// True when (r, t) and (r2, t2) are the same image line: equal, or the other
/// branch (-rho, theta + pi) modulo 2 pi.
bool same_line(const Vec2& s, const Vec2& s2, double tol) {
  const double dt = std::remainder(s[1] - s2[1], 2 * M_PI);
  if (std::abs(dt) < 1e-6) return std::abs(s[0] - s2[0]) < tol && std::abs(dt) < tol;
  return std::abs(s[0] + s2[0]) < tol && std::abs(std::abs(dt) - M_PI) < tol;
}

}  // namespace

TEST_CASE("line: projection conventions by hand (ViSP's a, b, c)", "[line]") {
  // Planes X = 0.05 (1, 0, 0, -0.05) and Z = 1 (0, 0, 1, -1):
  // a = A2 D1 - A1 D2 = 1, b = 0, c = C2 D1 - C1 D2 = -0.05: rho = 0.05, theta = 0.
  line::Planes L1{Vec4(1, 0, 0, -0.05), Vec4(0, 0, 1, -1)};
  CHECK(line::project(L1) == Vec2(0.05, 0));
  // The same planes swapped: a = -1, c = 0.05: the other branch rho = -0.05, theta = pi.
  line::Planes L2{L1.P2, L1.P1};
  CHECK(line::project(L2) == Vec2(-0.05, M_PI));
  // Horizontal line Y = -0.2, Z = 2 with P1 = (0, 1, 0, 0.2), P2 = (0, 0, 1, -2):
  // a = 0, b = B2 D1 - B1 D2 = 2, c = C2 D1 - C1 D2 = 0.2: rho = -c/|b| = -0.1,
  // theta = atan2(2, 0) = pi/2, i.e. the image line y = -0.2/2.
  line::Planes L3{Vec4(0, 1, 0, 0.2), Vec4(0, 0, 1, -2)};
  const Vec2 s3 = line::project(L3);
  CHECK(s3[0] == Approx(-0.1).epsilon(1e-15));
  CHECK(s3[1] == Approx(M_PI / 2).epsilon(1e-15));
  // Canonicalization leaves (rho, theta) as they are.
  for (const auto& L : {L1, L2, L3}) CHECK((line::project(line::canonical(L)) - line::project(L)).norm() < 1e-15);
  // A line through the origin images to a point: NaN where ViSP throws.
  CHECK_FALSE(line::project({Vec4(1, 0, 0, 0), Vec4(0, 1, 0, 0)}).allFinite());
}

TEST_CASE("line: ViSP example line 0 at cMod (servoSimuSquareLine2DCamVelocityDisplay)", "[line]") {
  // oP = (1, 0, 0, 0.05; 0, 0, 1, 0), cMod = translation (0, 0, 1): the camera-frame
  // planes are X = -0.05 and Z = 1. By hand, with k = sqrt(1 + 0.05^2):
  // P1 ~ N2 D1 - N1 D2 = (1, 0, 0.05) -> (1, 0, 0.05)/k, D1 = 0;
  // P2: unit normal towards the nearest point (-0.05, 0, 1), D2 = -k.
  // rho = -C1 / |(A1, B1)| = -0.05, theta = 0; the feature plane is P2.
  const line::Planes oP{Vec4(1, 0, 0, 0.05), Vec4(0, 0, 1, 0)};
  const line::Planes cP = line::change_frame(SE3(Mat3::Identity(), Vec3(0, 0, 1)), oP);
  const double k = std::sqrt(1.0025);
  CHECK((cP.P1 - Vec4(1 / k, 0, 0.05 / k, 0)).norm() < 1e-15);
  CHECK((cP.P2 - Vec4(-0.05 / k, 0, 1 / k, -k)).norm() < 1e-15);
  const Vec2 s = line::project(cP);
  CHECK(s[0] == Approx(-0.05).epsilon(1e-14));
  CHECK(s[1] == 0);
  const Vec4 pl = line::feature_plane(cP);
  CHECK(pl == cP.P2);
  // lambda_rho = (C + rho A)/D = (1/k + 0.0025/k)/(-k) = -1, lambda_theta = 0:
  // L_rho = [-1, 0, -0.05, 0, -1.0025, 0] (the kinematics of rho = X/Z: -1/Z, X/Z^2, ...),
  // L_theta = [0, 0, 0, 0.05, 0, -1].
  const Mat26 L = line::interaction(s[0], s[1], pl);
  Mat26 E;
  E << -1, 0, -0.05, 0, -1.0025, 0,  //
      0, 0, 0, 0.05, 0, -1;
  CHECK((L - E).norm() < 1e-14);
  // The same line given by Z = 1 and its interpretation plane (D2 = 0): ViSP swaps
  // the planes (|D2| < |D1|) so that D2' = D2 / (N2 . N2') is not 0; same normal form.
  const double k2 = std::sqrt(1.0025);
  const line::Planes viaInterp = line::canonical({Vec4(0, 0, 1, -1), Vec4(1, 0, 0.05, 0) * 3});
  CHECK((viaInterp.P2 - cP.P2).norm() < 1e-15);
  CHECK((viaInterp.P1 - cP.P1 * (viaInterp.P1[0] > 0 ? 1 : -1)).norm() < 1e-15);
  CHECK(std::abs(viaInterp.P2[3] + k2) < 1e-15);
}

TEST_CASE("line: interaction matrix matches numeric differentiation of the image line", "[line]") {
  Rng rng(41, 0);
  const LD h = 1e-6L;
  for (int i = 0; i < 25; ++i) {
    const Vec3 P = random_point(rng), Q = random_point(rng);
    // ViSP-style input: two arbitrary planes through the line, then canonical().
    const double f1 = rng.uniform(-M_PI, M_PI), k1 = rng.uniform(0.5, 2);
    const double f2 = rng.uniform(-M_PI, M_PI), k2 = -rng.uniform(0.5, 2);
    const line::Planes raw{plane_through(P, Q, f1, k1), plane_through(P, Q, f2, k2)};
    const line::Planes cP = line::canonical(raw);
    const Vec2 s = line::project(cP);
    INFO("P = " << P.transpose() << ", Q = " << Q.transpose() << ", s = " << s.transpose());
    REQUIRE(s.allFinite());
    // The image points lie on x cos(theta) + y sin(theta) = rho.
    const Vec2 n(std::cos(s[1]), std::sin(s[1]));
    CHECK(std::abs(n.dot(P.head<2>() / P.z()) - s[0]) < 1e-12);
    CHECK(std::abs(n.dot(Q.head<2>() / Q.z()) - s[0]) < 1e-12);
    // At h = 0 the independent construction reproduces s.
    const Vec2L s0 = moved_line(P, Q, s[1], Twist::Zero(), 0);
    CHECK(std::abs(double(s0[0]) - s[0]) < 1e-12);
    CHECK(std::abs(double(s0[1]) - s[1]) < 1e-12);

    const Mat26 L = line::interaction(s[0], s[1], line::feature_plane(cP));
    for (int j = 0; j < 6; ++j) {
      const Twist v = Twist::Unit(j);
      const Vec2L d = (moved_line(P, Q, s[1], v, h) - moved_line(P, Q, s[1], v, -h)) / (2 * h);
      INFO("column " << j);
      CHECK(std::abs(L(0, j) - d[0]) < 1e-8L * (1 + std::abs(d[0])));
      CHECK(std::abs(L(1, j) - d[1]) < 1e-8L * (1 + std::abs(d[1])));
    }
    Twist v;
    v << 0.3, -0.1, 0.25, -0.4, 0.6, 0.2;
    const Vec2L d = (moved_line(P, Q, s[1], v, h) - moved_line(P, Q, s[1], v, -h)) / (2 * h);
    CHECK(((L * v).cast<LD>() - d).norm() < 1e-8L * (1 + d.norm()));

    // The other branch (-rho, theta + pi) differentiates consistently: its rows are
    // -L_rho and L_theta.
    const Mat26 Lb = line::interaction(-s[0], s[1] + M_PI, line::feature_plane(cP));
    CHECK((Lb.row(0) + L.row(0)).norm() < 1e-12 * (1 + L.norm()));
    CHECK((Lb.row(1) - L.row(1)).norm() < 1e-12 * (1 + L.norm()));
  }
}

TEST_CASE("line: the interaction matrix does not depend on the plane through the line", "[line]") {
  Rng rng(42, 0);
  for (int i = 0; i < 25; ++i) {
    const Vec3 P = random_point(rng), Q = random_point(rng);
    const line::Planes cP = line::from_points(P, Q);
    const Vec2 s = line::project(cP);
    const Mat26 L = line::interaction(s[0], s[1], line::feature_plane(cP));
    INFO("P = " << P.transpose() << ", Q = " << Q.transpose());
    for (int k = 0; k < 8; ++k) {
      // Random plane through the line, any scale and sign; keep |D| well away from 0
      // (D -> 0 is a plane through the origin: the interpretation plane, excluded).
      const double phi = rng.uniform(-M_PI, M_PI), scale = (k % 2 ? -1 : 1) * rng.uniform(0.1, 10);
      const Vec4 pl = plane_through(P, Q, phi, scale);
      if (std::abs(pl[3]) < 0.05 * pl.head<3>().norm()) continue;
      CHECK((line::interaction(s[0], s[1], pl) - L).norm() < 1e-10 * (1 + L.norm()));
    }
    // The input planes' own P1 (a ViSP-style, non-canonical pair) gives it too.
    const line::Planes raw{plane_through(P, Q, 0.3, 2.0), plane_through(P, Q, 2.1, -0.7)};
    CHECK((line::interaction(s[0], s[1], raw.P1) - L).norm() < 1e-10 * (1 + L.norm()));
  }
  // A plane through the origin (D = 0): NaN where ViSP throws.
  CHECK_FALSE(line::interaction(0.1, 0.2, Vec4(1, 0, 0, 0)).allFinite());
  CHECK_FALSE(line::interaction(0.1, 0.2, Vec4(1, 0, 0, 5e-7)).allFinite());  // ViSP: |D| < 1e-6
  CHECK(line::interaction(0.1, 0.2, Vec4(1, 0, 0, 2e-6)).allFinite());
}

TEST_CASE("line: the 2-point construction equals ViSP's 2-plane one", "[line]") {
  Rng rng(43, 0);
  for (int i = 0; i < 50; ++i) {
    // Two random planes, their line by hand: u = N1 x N2, X0 the point of the line
    // in span(N1, N2) (N1.X0 = -D1, N2.X0 = -D2), so the line's nearest point to the origin.
    Vec4 A, B;
    A << rng.normal(), rng.normal(), rng.normal(), rng.uniform(-2, 2);
    B << rng.normal(), rng.normal(), rng.normal(), rng.uniform(-2, 2);
    const Vec3 n1 = A.head<3>(), n2 = B.head<3>(), u = n1.cross(n2);
    Eigen::Matrix2d G;
    G << n1.dot(n1), n1.dot(n2), n1.dot(n2), n2.dot(n2);
    const Vec2 ab = G.inverse() * Vec2(-A[3], -B[3]);
    const Vec3 X0 = ab[0] * n1 + ab[1] * n2;
    if (X0.norm() < 0.05 || u.norm() < 0.2) continue;  // near-degenerate draws
    const Vec3 P = X0 + rng.uniform(-2, 2) * u, Q = X0 + rng.uniform(-2, 2) * u;
    if ((P - Q).norm() < 0.1) continue;
    INFO("planes " << A.transpose() << " / " << B.transpose());

    const line::Planes cv = line::change_frame(SE3(), {A, B});
    const line::Planes pq = line::from_points(P, Q);
    // Normal form: P1 through the origin, unit normals, orthogonal, D2 < 0.
    CHECK(pq.P1[3] == 0);
    CHECK(std::abs(pq.P1.head<3>().norm() - 1) < 1e-15);
    CHECK(std::abs(pq.P2.head<3>().norm() - 1) < 1e-15);
    CHECK(std::abs(pq.P1.head<3>().dot(pq.P2.head<3>())) < 1e-15);
    CHECK(pq.P2[3] < 0);
    // ViSP's P2 is unique for the line: the unit normal towards X0, D2 = -|X0|.
    CHECK((cv.P2 - pq.P2).norm() < 1e-12);
    CHECK((cv.P2.head<3>() - X0.normalized()).norm() < 1e-12);
    CHECK(std::abs(cv.P2[3] + X0.norm()) < 1e-12);
    // P1 is, up to the sign the input orders set.
    CHECK(std::min((cv.P1 - pq.P1).norm(), (cv.P1 + pq.P1).norm()) < 1e-12);
    // Same image line, same interaction matrix up to the branch.
    const Vec2 s1 = line::project(cv), s2 = line::project(pq);
    CHECK(same_line(s1, s2, 1e-12));
    const Mat26 L1 = line::interaction(s1[0], s1[1], line::feature_plane(cv));
    const Mat26 L2 = line::interaction(s2[0], s2[1], line::feature_plane(pq));
    const double sgn =
        std::abs(s1[0] - s2[0]) < 1e-9 && std::abs(std::remainder(s1[1] - s2[1], 2 * M_PI)) < 1e-9 ? 1 : -1;
    CHECK((L1.row(0) - sgn * L2.row(0)).norm() < 1e-10);
    CHECK((L1.row(1) - L2.row(1)).norm() < 1e-10);
    // And the points are on both planes.
    for (const Vec3& X : {P, Q})
      for (const Vec4& pl : {cv.P1, cv.P2, pq.P1, pq.P2}) CHECK(std::abs(pl.head<3>().dot(X) + pl[3]) < 1e-12);
  }
  // from_points' sign: (cos theta, sin theta) is q - p turned by +90 deg (Z > 0).
  for (int i = 0; i < 20; ++i) {
    const Vec3 P = random_point(rng), Q = random_point(rng);
    const Vec2 d = Q.head<2>() / Q.z() - P.head<2>() / P.z();
    const Vec2 s = line::project(line::from_points(P, Q));
    CHECK((Vec2(std::cos(s[1]), std::sin(s[1])) - Vec2(-d.y(), d.x()).normalized()).norm() < 1e-12);
  }
  // A line through the origin: NaN.
  CHECK_FALSE(line::from_points(Vec3(0.1, 0.2, 1), Vec3(0.2, 0.4, 2)).P1.allFinite());
}

TEST_CASE("line: change_frame moves the planes like the points", "[line]") {
  Rng rng(44, 0);
  for (int i = 0; i < 20; ++i) {
    const Vec3 tu{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    const Vec3 t{rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(1, 3)};
    const SE3 cMo(rotation::from_thetau(tu), t);
    const Vec3 Po = random_point(rng) - Vec3(0, 0, 1.5), Qo = random_point(rng) - Vec3(0, 0, 1.5);
    const line::Planes oP{plane_through(Po, Qo, 0.4, 1.0), plane_through(Po, Qo, 1.9, 3.0)};
    const line::Planes cP = line::change_frame(cMo, oP);
    const Vec3 Pc = cMo.act(Po), Qc = cMo.act(Qo);
    for (const Vec3& X : {Pc, Qc})
      for (const Vec4& pl : {cP.P1, cP.P2}) CHECK(std::abs(pl.head<3>().dot(X) + pl[3]) < 1e-12);
    CHECK((cP.P2 - line::from_points(Pc, Qc).P2).norm() < 1e-12);
  }
}

TEST_CASE("line: the measured line's branch follows the reference", "[line]") {
  // Image line x cos(t) + y sin(t) = r through p, q; any order of p, q.
  auto points = [](double r, double t, double a, double b, Vec2& p, Vec2& q) {
    const Vec2 n(std::cos(t), std::sin(t)), d(-std::sin(t), std::cos(t));
    p = r * n + a * d, q = r * n + b * d;
  };
  Vec2 p, q;
  for (const Vec2& ref :
       {Vec2(0.2, 0.3), Vec2(-0.1, -2.0), Vec2(0.05, 3.1), Vec2(0.3, -3.13), Vec2(0, 1.0), Vec2(-0.4, 7.0)}) {
    INFO("ref " << ref.transpose());
    points(ref[0], ref[1], -0.3, 0.2, p, q);
    for (const auto& [a, b] : {std::pair{p, q}, std::pair{q, p}}) {
      const Vec2 s = line::measure(a, b, ref);
      CHECK(std::abs(s[0] - ref[0]) < 1e-14);
      CHECK(std::abs(s[1] - ref[1]) < 1e-14);
    }
    // Slightly off the reference (noise): the nearest branch, theta not wrapped away
    // from the reference (no 2 pi jump near +-pi).
    points(ref[0] + 0.01, ref[1] - 0.02, -0.3, 0.2, p, q);
    for (const auto& [a, b] : {std::pair{p, q}, std::pair{q, p}}) {
      const Vec2 s = line::measure(a, b, ref);
      CHECK(std::abs(s[0] - (ref[0] + 0.01)) < 1e-14);
      CHECK(std::abs(s[1] - (ref[1] - 0.02)) < 1e-14);
      // The measured pair is the image line through a, b.
      CHECK(std::abs(a.x() * std::cos(s[1]) + a.y() * std::sin(s[1]) - s[0]) < 1e-15);
      CHECK(std::abs(b.x() * std::cos(s[1]) + b.y() * std::sin(s[1]) - s[0]) < 1e-15);
    }
    // The reference given on the other branch: the result follows it.
    const Vec2 other(-ref[0], ref[1] - M_PI);
    points(ref[0], ref[1] + 0.05, 0.1, 0.5, p, q);
    const Vec2 s = line::measure(p, q, other);
    CHECK(std::abs(s[0] + ref[0]) < 1e-14);
    CHECK(std::abs(s[1] - (ref[1] - M_PI + 0.05)) < 1e-13);
  }
  // Across theta = pi: reference 3.1, line at normal angle -3.1 (= 3.1832 - 2 pi):
  // theta = 3.1832, rho unchanged.
  points(0.2, -3.1, 0, 1, p, q);
  const Vec2 s = line::measure(p, q, Vec2(0.2, 3.1));
  CHECK(s[0] == Approx(0.2).epsilon(1e-14));
  CHECK(s[1] == Approx(2 * M_PI - 3.1).epsilon(1e-14));
  // Noisy points of the projected 3-D line stay on the projection's branch.
  Rng rng(45, 0);
  for (int i = 0; i < 100; ++i) {
    const Vec3 P = random_point(rng), Q = random_point(rng);
    const Vec2 ref =
        line::project(line::canonical({plane_through(P, Q, 0.2 * i, 1), plane_through(P, Q, 0.2 * i + 1.5, 1)}));
    const Vec2 pn = P.head<2>() / P.z() + Vec2{rng.normal(0, 1e-3), rng.normal(0, 1e-3)};
    const Vec2 qn = Q.head<2>() / Q.z() + Vec2{rng.normal(0, 1e-3), rng.normal(0, 1e-3)};
    if ((pn - qn).norm() < 0.1) continue;
    const Vec2 sm = line::measure(pn, qn, ref);
    CHECK(std::abs(sm[0] - ref[0]) < 0.05);
    CHECK(std::abs(sm[1] - ref[1]) < 0.1);
  }
  CHECK_FALSE(line::measure(p, p, Vec2(0, 0)).allFinite());
}

TEST_CASE("line: error wraps theta into [-pi, pi] like vpFeatureLine::error", "[line]") {
  CHECK(line::error(Vec2(0.3, 0.5), Vec2(0.1, 0.2)) == Vec2(0.3 - 0.1, 0.5 - 0.2));
  // 3.1 - (-3.1) = 6.2 -> 6.2 - 2 pi.
  CHECK(line::error(Vec2(0, 3.1), Vec2(0, -3.1))[1] == Approx(6.2 - 2 * M_PI).epsilon(1e-14));
  CHECK(line::error(Vec2(0, -3.1), Vec2(0, 3.1))[1] == Approx(2 * M_PI - 6.2).epsilon(1e-14));
  // Several turns away.
  CHECK(line::error(Vec2(0, 0.1 + 6 * M_PI), Vec2(0, 0))[1] == Approx(0.1).epsilon(1e-12));
  // +-pi exactly are kept (ViSP's strict comparisons).
  CHECK(line::error(Vec2(0, M_PI), Vec2(0, 0))[1] == M_PI);
  CHECK(line::error(Vec2(0, -M_PI), Vec2(0, 0))[1] == -M_PI);
  // rho is never wrapped; no sign flip between branches (the branch must match).
  CHECK(line::error(Vec2(-0.2, M_PI), Vec2(0.2, 0)) == Vec2(-0.4, M_PI));
}
