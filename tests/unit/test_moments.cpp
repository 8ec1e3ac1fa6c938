// Image-moment features of discrete points (ViSP's servoMomentPoints
// selection): closed forms derived by hand, the invariances the features are
// built for, alpha's +-pi disambiguation, ViSP's error wrap, and both
// interaction matrices against numeric differentiation of the features under
// a small camera motion.
#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "support/expm.hpp"
#include "ibvs/features/moments.hpp"
#include "ibvs/random/rng.hpp"

using namespace ibvs;
using namespace ibvs::moments;

namespace {

using LD = long double;
using Vec3L = Eigen::Matrix<LD, 3, 1>;
using Mat4L = Eigen::Matrix<LD, 4, 4>;
constexpr double kPi = 3.14159265358979323846;

using test::expm_twist;

/// Image points s = (x0, y0, ...) of camera-frame points X after the camera
/// moved by exp(v h): X' = exp(v h)^-1 X (spec, "Kinematics").
VecX moved_points(const std::vector<Vec3>& X, const Twist& v, LD h) {
  const Mat4L T = expm_twist(v * double(h));
  const Eigen::Matrix<LD, 3, 3> R = T.topLeftCorner<3, 3>();
  const Vec3L t = T.topRightCorner<3, 1>();
  VecX s(2 * X.size());
  for (std::size_t k = 0; k < X.size(); ++k) {
    const Vec3L Xp = R.transpose() * (X[k].cast<LD>() - t);
    s[2 * k] = double(Xp.x() / Xp.z());
    s[2 * k + 1] = double(Xp.y() / Xp.z());
  }
  return s;
}

VecX image(const std::vector<Vec3>& X) { return moved_points(X, Twist::Zero(), 0); }

/// n points on the plane n.X = d (camera frame) around the point P0, spread
/// r in two in-plane directions; the plane as 1/Z = A x + B y + C follows
/// from n.(x, y, 1) Z = d: (A, B, C) = n / d.
struct Scene {
  std::vector<Vec3> X;
  Plane p;
};

Scene planar_scene(Rng& rng, int n, double tilt_max) {
  const double tilt = rng.uniform(0, tilt_max), az = rng.uniform(-kPi, kPi);
  const Vec3 nrm(std::sin(tilt) * std::cos(az), std::sin(tilt) * std::sin(az), std::cos(tilt));
  const Vec3 P0(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(0.8, 2.0));
  const double d = nrm.dot(P0);
  const Vec3 e1 = nrm.unitOrthogonal(), e2 = nrm.cross(e1);
  const double r = rng.uniform(0.1, 0.4);
  Scene sc;
  for (int k = 0; k < n; ++k) sc.X.push_back(P0 + rng.uniform(-r, r) * e1 + rng.uniform(-r, r) * e2);
  sc.p.A = nrm.x() / d, sc.p.B = nrm.y() / d, sc.p.C = nrm.z() / d;
  return sc;
}

/// The servoMomentPoints object: (x, y) / 20 on the object plane z = 0
/// (the example's 8 points; (1, 0) is listed twice and counts twice).
const double kObjX[8] = {1, 3, 4, -1, -3, -2, -1, 1};
const double kObjY[8] = {0, 1, 4, 4, -2, -2, 1, 0};

/// Points seen from the desired pose cdMo = (0, 0, 1, 0, 0, 0): s = (x/20, y/20).
VecX servo_desired() {
  VecX s(16);
  for (int k = 0; k < 8; ++k) s[2 * k] = kObjX[k] / 20, s[2 * k + 1] = kObjY[k] / 20;
  return s;
}

/// x' = k R(th) x + t for every image point.
VecX similar(const VecX& s, double k, double th, double tx, double ty) {
  VecX o(s.size());
  const double c = std::cos(th), sn = std::sin(th);
  for (Eigen::Index i = 0; i < s.size(); i += 2) {
    o[i] = k * (c * s[i] - sn * s[i + 1]) + tx;
    o[i + 1] = k * (sn * s[i] + c * s[i + 1]) + ty;
  }
  return o;
}

/// d features / dt along the twist v by the five-point stencil
/// (8 (f(h) - f(-h)) - (f(2h) - f(-2h))) / 12h: truncation O(h^4), so h can be
/// large enough (1e-4) for the rounding of the features (~1e-13 |c| for the
/// invariants, whose I6 may nearly cancel) not to swamp the quotient.
/// Alpha's differences are taken modulo 2 pi (no +-pi switch is crossed).
Vec6 numeric_rate(const std::vector<Vec3>& X, const Reference& ref, const Twist& v, double h) {
  auto diff = [&](double k) {
    Vec6 d = features(moved_points(X, v, k * h), ref) - features(moved_points(X, v, -k * h), ref);
    d[kAlpha] = std::remainder(d[kAlpha], 2 * kPi);
    return d;
  };
  return (8 * diff(1) - diff(2)) / (12 * h);
}

}  // namespace

TEST_CASE("servoMomentPoints' desired image: reference and desired features by hand", "[moments]") {
  // In units of 1/20: sum x = 2, sum y = 6, sum x^2 = sum y^2 = 42, sum xy = 24,
  // sum x^3 = 56, sum y^3 = 114, sum x^2 y = 52, sum x y^2 = 30, N = 8,
  // xg = 1/4, yg = 3/4. mu20 = 42 - 4/8 = 41.5, mu02 = 42 - 36/8 = 37.5,
  // mu11 = 24 - 12/8 = 22.5; mu30 = 56 - 3(1/4)42 + 2*8(1/4)^3 = 24.75,
  // mu03 = 114 - 3(3/4)42 + 2*8(3/4)^3 = 26.25,
  // mu21 = 52 - (3/4)42 - 2(1/4)24 + 2*8(1/4)^2(3/4) = 9.25,
  // mu12 = 30 - (1/4)42 - 2(3/4)24 + 2*8(1/4)(3/4)^2 = -14.25.
  const VecX sd = servo_desired();
  const Reference ref = Reference::of_desired(sd, 1.0);
  CHECK(ref.Z == 1.0);
  CHECK(ref.a == Approx(79.0 / 400).epsilon(1e-14));
  CHECK(ref.mu3[0] == Approx(24.75 / 8000).epsilon(1e-12));
  CHECK(ref.mu3[1] == Approx(9.25 / 8000).epsilon(1e-12));
  CHECK(ref.mu3[2] == Approx(-14.25 / 8000).epsilon(1e-12));
  CHECK(ref.mu3[3] == Approx(26.25 / 8000).epsilon(1e-12));
  CHECK(ref.alpha == Approx(0.5 * std::atan2(45.0, 4.0)).epsilon(1e-14));

  const Moments m = raw(sd);
  CHECK(m(0, 0) == 8);
  CHECK(m(1, 0) == Approx(2.0 / 20).epsilon(1e-15));
  CHECK(m(2, 1) == Approx(52.0 / 8000).epsilon(1e-14));
  CHECK(m(5, 0) == Approx((1 + 243 + 1024 - 1 - 243 - 32 - 1 + 1) / 3.2e6).epsilon(1e-14));
  const Moments mu = centred(m);
  CHECK(mu(1, 0) == Approx(0).margin(1e-17));
  CHECK(mu(1, 1) == Approx(22.5 / 400).epsilon(1e-13));

  // At the desired pose an = Z* sqrt(a*/a*) = Z*, xn = Z* xg*, and alpha is
  // the reference's own (turned back by 0: same mu3 signs, no +-pi).
  const Vec6 f = features(sd, ref);
  CHECK(f[kXn] == Approx(0.0125).epsilon(1e-14));
  CHECK(f[kYn] == Approx(0.0375).epsilon(1e-14));
  CHECK(f[kAn] == 1.0);
  CHECK(f[kAlpha] == Approx(0.5 * std::atan2(45.0, 4.0)).epsilon(1e-14));
  CHECK(std::isfinite(f[kC4]));
  CHECK(std::isfinite(f[kC6]));
}

TEST_CASE("a square of 4 points on the axis: xn = yn = 0, an = depth, alpha = 0, c4 c6 undefined", "[moments]") {
  const double d = 0.1, Zs = 0.8;
  auto square = [&](double Z) {
    VecX s(8);
    s << d / Z * Zs, d / Z * Zs, -d / Z * Zs, d / Z * Zs, -d / Z * Zs, -d / Z * Zs, d / Z * Zs, -d / Z * Zs;
    return s;
  };
  const Reference ref = Reference::of_desired(square(Zs), Zs);
  CHECK(ref.a == Approx(8 * d * d).epsilon(1e-14));  // mu20 = mu02 = 4 d^2
  CHECK(ref.mu3.isZero(0));                          // symmetric: alpha stays in [-pi/2, pi/2]
  const Vec6 f = features(square(Zs), ref);
  CHECK(f[kXn] == 0);
  CHECK(f[kYn] == 0);
  CHECK(f[kAn] == Zs);
  CHECK(f[kAlpha] == 0);  // atan2(2 mu11 = 0, mu20 - mu02 = 0)
  // All third-order moments vanish, so I6 = I7 = I9 = 0: c4 = c6 = 0/0 (why
  // ViSP's servoMomentPoints needs a non-symmetric object).
  CHECK(std::isnan(f[kC4]));
  CHECK(std::isnan(f[kC6]));
  // The same square twice as far: a = a*/4, an = Z* sqrt(4) = 2 Z*.
  const Vec6 g = features(square(2 * Zs), ref);
  CHECK(g[kAn] == Approx(2 * Zs).epsilon(1e-14));
  CHECK(g[kXn] == 0);
}

TEST_CASE("a fronto-parallel object: (xn, yn, an) is its 3D centroid", "[moments]") {
  // Points at depth Zo: x = X/Zo, so a = a3/Zo^2 with a3 the 3D mu20 + mu02
  // (rotation-invariant), a* = a3/Z*^2, an = Z* sqrt(a*/a) = Zo and
  // xn = an xg = Zo (Xg/Zo) = Xg.
  Rng rng(401, 0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Vec2> P;
    for (int k = 0; k < 7; ++k) P.emplace_back(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2));
    const double Zs = rng.uniform(0.5, 1.5), Zo = rng.uniform(0.5, 3), th = rng.uniform(-kPi, kPi);
    const Vec2 t(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3));
    VecX sd(14), s(14);
    Vec2 G = Vec2::Zero();
    for (int k = 0; k < 7; ++k) {
      sd.segment<2>(2 * k) = P[k] / Zs;
      const Vec2 Q = Eigen::Rotation2Dd(th) * P[k] + t;  // the object moved in its plane
      s.segment<2>(2 * k) = Q / Zo;
      G += Q / 7;
    }
    const Vec6 f = features(s, Reference::of_desired(sd, Zs));
    CHECK(f[kAn] == Approx(Zo).epsilon(1e-12));
    CHECK(f[kXn] == Approx(G.x()).margin(1e-12));
    CHECK(f[kYn] == Approx(G.y()).margin(1e-12));
  }
}

TEST_CASE("c4 and c6 are invariant to image translation, rotation and scale", "[moments]") {
  Rng rng(402, 0);
  for (int trial = 0; trial < 20; ++trial) {
    VecX s(12);
    for (int i = 0; i < 12; ++i) s[i] = rng.uniform(-0.3, 0.3);
    const Reference ref = Reference::of_desired(s, 1.0);
    const Vec6 f = features(s, ref);
    const double k = rng.uniform(0.3, 3), th = rng.uniform(-kPi, kPi);
    const Vec6 g = features(similar(s, k, th, rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)), ref);
    INFO("trial " << trial << " c4 " << f[kC4] << " c6 " << f[kC6]);
    CHECK(g[kC4] == Approx(f[kC4]).epsilon(1e-9).margin(1e-9));
    CHECK(g[kC6] == Approx(f[kC6]).epsilon(1e-9).margin(1e-9));
    CHECK(g[kAn] == Approx(f[kAn] / k).epsilon(1e-12));  // a scales by k^2
  }
}

TEST_CASE("alpha follows an in-image rotation around the full circle (non-symmetric reference)", "[moments]") {
  // Points turned by th about the centroid and translated: the principal axis
  // turns by th, and the sign test of vpMomentAlpha picks the branch, so
  // alpha = alpha* + th modulo 2 pi for every th (not only modulo pi).
  const VecX sd = servo_desired();
  const Reference ref = Reference::of_desired(sd, 1.0);
  int flipped = 0;
  for (int i = -179; i <= 179; i += 7) {
    const double th = i * kPi / 180;
    const Vec6 f = features(similar(sd, 1.3, th, 0.05, -0.02), ref);
    INFO("th = " << i << " deg, alpha = " << f[kAlpha]);
    CHECK(std::abs(std::remainder(f[kAlpha] - ref.alpha - th, 2 * kPi)) < 1e-12);
    CHECK(std::abs(f[kAlpha]) <= kPi);
    if (std::abs(f[kAlpha]) > kPi / 2) ++flipped;
  }
  CHECK(flipped > 10);  // the +-pi branch was exercised
}

TEST_CASE("alpha: third-order moments below the threshold do not vote for a +-pi switch", "[moments]") {
  // A set symmetric about the x axis has mu21 = mu03 = 0 and mu11 = 0, while
  // mu30, mu12 are not 0 (the reference is not "symmetric"). Moving one
  // point by +eps (reference) and -eps (current) in y gives mu21, mu03 of
  // opposite signs but ~1e-10, far below vpMomentAlpha's 1e-6: only mu30 and
  // mu12, of the same signs as the reference's, vote, so alpha stays ~0
  // (a sign test without the threshold would move it by pi).
  auto set = [](double eps) {
    VecX s(10);
    s << 0.3, 0.0, -0.1, 0.1, -0.1, -0.1, 0.05, 0.15 + eps, 0.05, -0.15;  // mu20 > mu02
    return s;
  };
  const Reference ref = Reference::of_desired(set(1e-8), 1.0);
  REQUIRE(std::abs(ref.mu3[0]) > 1e-3);  // mu30
  REQUIRE(std::abs(ref.mu3[1]) < 1e-8);  // mu21
  const Vec6 f = features(set(-1e-8), ref);
  CHECK(std::abs(f[kAlpha]) < 1e-6);
  const Vec4 r = rotated_mu3(centred(raw(set(-1e-8))), f[kAlpha] - ref.alpha);
  CHECK((r[1] * ref.mu3[1] < 0 || r[3] * ref.mu3[3] < 0));  // the sub-threshold signs do disagree
  // The same set turned by pi: now mu30 and mu12 disagree, and alpha is pi away.
  CHECK(std::abs(std::abs(features(similar(set(-1e-8), 1, kPi, 0, 0), ref)[kAlpha]) - kPi) < 1e-6);
}

TEST_CASE("alpha of a symmetric reference is the axis angle in [-pi/2, pi/2]", "[moments]") {
  // Four points (+-2d, +-d): mu11 = 0, mu20 > mu02, every mu3 = 0.
  VecX rect(8);
  rect << 0.2, 0.1, -0.2, 0.1, -0.2, -0.1, 0.2, -0.1;
  const Reference ref = Reference::of_desired(rect, 1.0);
  CHECK(ref.alpha == 0);
  CHECK(ref.mu3.isZero(1e-17));
  const double th = 120 * kPi / 180;  // turned by 120 deg: the axis reads -60 deg
  CHECK(features(similar(rect, 1, th, 0, 0), ref)[kAlpha] == Approx(th - kPi).epsilon(1e-12));
  CHECK(features(similar(rect, 1, 0.3, 0, 0), ref)[kAlpha] == Approx(0.3).epsilon(1e-12));
}

TEST_CASE("the error wraps alpha once, like vpFeatureMomentAlpha::error, and nothing else", "[moments]") {
  Vec6 s, sd;
  s << 0.1, -3.0, 4.0, 2.5, -1.0, 3.0;
  sd << 0.3, 3.5, -3.0, 0.5, 1.0, -3.0;
  const Vec6 e = error(s, sd);
  CHECK(e[kXn] == Approx(-0.2));
  CHECK(e[kYn] == -6.5);  // not an angle: no wrap
  CHECK(e[kAn] == 7.0);
  CHECK(e[kC4] == 2.0);
  CHECK(e[kC6] == -2.0);
  CHECK(e[kAlpha] == Approx(6.0 - 2 * kPi).epsilon(1e-15));
  CHECK(wrap_alpha(-6.0) == Approx(2 * kPi - 6.0).epsilon(1e-15));
  CHECK(wrap_alpha(3.0) == 3.0);
  CHECK(wrap_alpha(-kPi) == -kPi);                  // the edges are kept
  CHECK(wrap_alpha(8.0) == Approx(8.0 - 2 * kPi));  // one step only (ViSP's ifs)
  CHECK(kIsAngle[kAlpha]);
  CHECK_FALSE((kIsAngle[kXn] || kIsAngle[kYn] || kIsAngle[kAn] || kIsAngle[kC4] || kIsAngle[kC6]));
}

TEST_CASE("fronto-parallel plane: c4, c6 move only with wx, wy and alpha with wz at -1", "[moments]") {
  // With A = B = 0 every point moves by -C (vx, vy) (a translation of the
  // image), C x vz (a scaling) and (y, -x) wz (a rotation): c4 and c6 are
  // invariant to all three, alpha to the first two, and dalpha/dwz = -1.
  Rng rng(403, 0);
  for (int trial = 0; trial < 10; ++trial) {
    VecX s(14);
    for (int i = 0; i < 14; ++i) s[i] = rng.uniform(-0.3, 0.3);
    const Plane p{0, 0, 1 / rng.uniform(0.5, 2)};
    const Reference ref = Reference::of_desired(similar(s, 1.2, 0.4, 0.01, 0.02), 1.0);
    for (const Mat6& L : {interaction(s, p, ref), interaction_exact(s, p, ref)}) {
      for (int r : {kC4, kC6})
        for (int c : {0, 1, 2, 5}) CHECK(std::abs(L(r, c)) < 1e-9 * (1 + L.row(r).norm()));
      for (int c : {0, 1, 2}) CHECK(std::abs(L(kAlpha, c)) < 1e-12);
      CHECK(L(kAlpha, 5) == Approx(-1).epsilon(1e-12));
      CHECK(L(kAn, 5) == Approx(0).margin(1e-12));  // an is invariant to rotations about z
    }
  }
}

TEST_CASE("interaction matrices match numeric differentiation of the features", "[moments]") {
  // ViSP's DISCRETE closed forms (delta = 0, epsilon = 1, beta = 2) turn out
  // to be the exact derivatives for discrete points: every row of
  // interaction() is checked at the same 1e-6 (relative to 1 + |rate|) as
  // interaction_exact(), on random non-symmetric planar sets of 5 to 9
  // points, fronto-parallel and tilted planes. Worst seen: 1.4e-7 for both.
  Rng rng(404, 0);
  const double h = 1e-4;
  double worst_visp = 0, worst_exact = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const int n = 5 + trial % 5;
    // Sets whose I6 nearly vanishes (|c4| or |c6| > 50) are drawn again: the
    // invariants are then ill-conditioned and their rounding over h swamps
    // the difference quotient in double (seen: c6 = 2400, quotient off by
    // 1e-4 where the rate is 0).
    Scene sc;
    VecX s;
    Reference ref;
    do {
      sc = planar_scene(rng, n, trial % 3 == 0 ? 0.0 : 1.0);  // fronto-parallel, or up to 57 deg of tilt
      s = image(sc.X);
      // The reference: another view of a similar set (any non-symmetric one will do).
      ref = Reference::of_desired(similar(s, 1.1, 0.3, -0.02, 0.01), rng.uniform(0.5, 1.5));
    } while (features(s, ref).segment<2>(kC4).cwiseAbs().maxCoeff() > 50);
    const Mat6 Lv = interaction(s, sc.p, ref);
    const Mat6 Le = interaction_exact(s, sc.p, ref);
    INFO("trial " << trial << ", n = " << n << ", plane " << sc.p.A << " " << sc.p.B << " " << sc.p.C);
    for (int j = 0; j < 6; ++j) {
      const Vec6 d = numeric_rate(sc.X, ref, Twist::Unit(j), h);
      for (int r = 0; r < 6; ++r) {
        INFO("column " << j << ", row " << r << ": numeric " << d[r] << ", ViSP " << Lv(r, j) << ", exact "
                       << Le(r, j));
        const double tol = 1e-6 * (1 + std::abs(d[r]));
        CHECK(std::abs(Le(r, j) - d[r]) < tol);
        CHECK(std::abs(Lv(r, j) - d[r]) < tol);
        worst_exact = std::max(worst_exact, std::abs(Le(r, j) - d[r]) / (1 + std::abs(d[r])));
        worst_visp = std::max(worst_visp, std::abs(Lv(r, j) - d[r]) / (1 + std::abs(d[r])));
      }
    }
    // Both are linear in the twist: a general twist against its own difference.
    Twist v;
    v << 0.3, -0.1, 0.25, -0.4, 0.6, 0.2;
    const Vec6 d = numeric_rate(sc.X, ref, v, h);
    CHECK((Lv * v - d).norm() < 1e-6 * (1 + d.norm()));
    CHECK((Le * v - d).norm() < 1e-6 * (1 + d.norm()));
  }
  WARN("worst |L - numeric| / (1 + |numeric|): ViSP " << worst_visp << ", exact " << worst_exact);
}

TEST_CASE("ViSP 3.5.0's own numbers for servoMomentPoints' first iteration", "[moments]") {
  // Printed (%.17g) by a throwaway program linked against Debian's ViSP
  // 3.5.0-4 (libvisp-vs-dev), set up as servoMomentPoints does: vpMomentObject(6)
  // DISCRETE from the 8 points tracked at cMo = (0.05, 0.1, 1.5, 30 deg, 20 deg,
  // -15 deg) and cdMo = (0, 0, 1, 0, 0, 0), vpMomentCommon(getSurface(dst),
  // getMu3(dst), getAlpha(dst), 1), vpFeatureMomentCommon::updateAll(A, B, C)
  // with planeToABC of the plane z = 0 moved by cMo, and a vpServo with
  // gravity-normalized, an, c-invariant (1 << 3 | 1 << 5), alpha (CURRENT).
  VecX s(16);
  s << 0.064449324470326808, 0.062337663949769716, 0.1385244751041633, 0.081057604494616783, 0.19709226534734328,
      0.1564057003083073, 0.043894529787328815, 0.17091893286517626, -0.078753438710558399, 0.026148102542661898,
      -0.049391622392635171, 0.021333825925736533, 0.013671120441281555, 0.096964346201071777, 0.064449324470326808,
      0.062337663949769716;
  const Plane p{0.21861612861222171, -0.44955670723516833, 0.68934990952860387};
  Vec6 s_visp, sd_visp, e_visp;
  s_visp << 0.077916779911841677, 0.13400379880972729, 1.5823237106709738, -0.42728777604835133, 1.1410541676488379,
      0.44393525895565505;
  sd_visp << 0.012500000000000004, 0.037499999999999999, 1, 0.29521001374469125, 0.51423679813591539,
      0.74107022246372967;
  e_visp << 0.065416779911841666, 0.096503798809727287, 0.58232371067097377, -0.72249778979304258, 0.62681736951292255,
      -0.29713496350807461;
  Mat6 L_visp;
  L_visp << -1.0450728466107333, -0.0045599109706181981, 0.00082608749315885141, 0.0010759635008927865,
      -1.588315007424969, 0.13400379880972729,  //
      0.0042882616533331634, -1.055408547431151, -0.00035102586367196026, 1.5807294365662377, 0.0048840974698686167,
      -0.077916779911841677,  //
      0.050636012948146542, -0.092602071794054025, -1.0409295428821244, -0.20230200611540383, 0.18800561552042816,
      0,  //
      0.49560886481040889, 1.5010463469211581, -0.23159685597761992, -0.49272898694338302, 2.0726122989348261,
      -2.9526230174151118e-17,  //
      0.95586134650693089, -2.3808876125323084, 0.38101527585550032, 3.957206542551333, -9.8803506982128102,
      -2.952623017415112e-16,  //
      0.084187054882830875, 0.034357511911050076, -0.0123713642339962, 0.046651347559459218, -0.039343217801528906, -1;
  const Reference ref = Reference::of_desired(servo_desired(), 1.0);
  // ViSP's getSurface, getAlpha, getMu3 of the desired object.
  CHECK(ref.a == Approx(0.19750000000000006).epsilon(1e-14));
  CHECK(ref.alpha == Approx(0.74107022246372967).epsilon(1e-14));
  CHECK(ref.mu3[0] == Approx(0.0030937500000000001).epsilon(1e-13));
  CHECK(ref.mu3[3] == Approx(0.0032812499999999994).epsilon(1e-13));
  const Vec6 f = features(s, ref), fd = features(servo_desired(), ref);
  const Vec6 e = error(f, fd);
  const Mat6 L = interaction(s, p, ref), Le = interaction_exact(s, p, ref);
  for (int r = 0; r < 6; ++r) {
    INFO("row " << r);
    CHECK(f[r] == Approx(s_visp[r]).epsilon(1e-12));
    CHECK(fd[r] == Approx(sd_visp[r]).epsilon(1e-12));
    CHECK(e[r] == Approx(e_visp[r]).epsilon(1e-12));
    for (int c = 0; c < 6; ++c) {
      INFO("column " << c);
      CHECK(std::abs(L(r, c) - L_visp(r, c)) < 1e-12 * (1 + std::abs(L_visp(r, c))));
      CHECK(std::abs(Le(r, c) - L_visp(r, c)) < 1e-11 * (1 + std::abs(L_visp(r, c))));
    }
  }
}

TEST_CASE("ViSP's closed forms equal the chain rule through the points", "[moments]") {
  // Tighter than differentiation can check: on well-conditioned sets
  // (|c4|, |c6| <= 50) the two matrices agree to rounding. Where I6 nearly
  // vanishes both lose digits to cancellation (seen: 1e-7 relative on c6's
  // row at c6 ~ 1e5), which is rounding, not a difference of formulas.
  Rng rng(405, 0);
  int used = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Scene sc = planar_scene(rng, 5 + trial % 6, 1.2);
    const VecX s = image(sc.X);
    const Reference ref = Reference::of_desired(similar(s, 0.9, -1.0, 0.03, 0.0), 1.0);
    if (features(s, ref).segment<2>(kC4).cwiseAbs().maxCoeff() > 50) continue;
    ++used;
    const Mat6 Lv = interaction(s, sc.p, ref), Le = interaction_exact(s, sc.p, ref);
    INFO("trial " << trial << "\nViSP\n" << Lv << "\nexact\n" << Le);
    CHECK(((Lv - Le).array().abs() <= 1e-9 * (1 + Le.array().abs())).all());
  }
  CHECK(used > 300);
}
