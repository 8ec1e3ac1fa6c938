// Ellipse features (xc, yc, n20, n11, n02), n_ij = mu_ij / area, of the image of
// a 3-D circle as ViSP 3.5.0 defines them: closed forms by hand, the projection
// against the moments of the projected contour (Green's theorem), the
// interaction matrix against numeric differentiation of the projection under a
// small camera motion, the conic fit against the projection, the sampling.
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "support/expm.hpp"
#include "ibvs/features/ellipse.hpp"
#include "ibvs/geometry/rotation.hpp"
#include "ibvs/random/rng.hpp"

// Draws are sequenced (braced lists, named variables): function arguments are
// evaluated in an unspecified order, so the random cases would differ by compiler.

using namespace ibvs;
using ellipse::Circle;

namespace {

using LD = long double;
using Vec3L = Eigen::Matrix<LD, 3, 1>;
using Vec5L = Eigen::Matrix<LD, 5, 1>;
using Mat3L = Eigen::Matrix<LD, 3, 3>;
using Mat4L = Eigen::Matrix<LD, 4, 4>;

using test::expm_twist;

/// Features of the circle (centre c, normal N, radius r), derived here without
/// ViSP's formulas. The ray X = Z m, m = (x, y, 1), meets the plane N.(X - c) = 0
/// at Z = d / (N.m), d = N.c, and the sphere |X - c| = r where
/// Z^2 |m|^2 - 2 Z m.c + |c|^2 - r^2 = 0; so the image is m^T Q m = 0 with
/// Q = d^2 I - d (N c^T + c N^T) + (|c|^2 - r^2) N N^T. Writing it
/// (p - p0)^T M (p - p0) = k (M the top-left 2x2, p0 = -M^-1 g, k = p0^T M p0 - Q22),
/// the ellipse is p0 + A u over the unit disc with A A^T = k M^-1; the disc's
/// moments over its area are I/4, so (n20, n11; n11, n02) = k M^-1 / 4.
Vec5L features(const Vec3L& c, const Vec3L& N, LD r) {
  const LD d = N.dot(c);
  const Mat3L Q = d * d * Mat3L::Identity() - d * (N * c.transpose() + c * N.transpose()) +
                  (c.squaredNorm() - r * r) * N * N.transpose();
  const Eigen::Matrix<LD, 2, 2> M = Q.topLeftCorner<2, 2>();
  const Eigen::Matrix<LD, 2, 2> Mi = M.inverse();
  const Eigen::Matrix<LD, 2, 1> p0 = -Mi * Q.topRightCorner<2, 1>();
  const LD k = p0.dot(M * p0) - Q(2, 2);
  const Eigen::Matrix<LD, 2, 2> n = k * Mi / 4;
  Vec5L s;
  s << p0.x(), p0.y(), n(0, 0), n(0, 1), n(1, 1);
  return s;
}

/// features() of the circle after the camera moved by exp(v h): X' = exp(v h)^-1 X.
Vec5L moved_features(const Circle& C, const Twist& v, LD h) {
  const Mat4L T = expm_twist(v * double(h));
  const Mat3L R = T.topLeftCorner<3, 3>();
  const Vec3L t = T.topRightCorner<3, 1>();
  return features(R.transpose() * (C.X0.cast<LD>() - t), R.transpose() * C.N.cast<LD>(), LD(C.R));
}

/// (xc, yc, n20, n11, n02) of the polygon p (vertices in order, either sense) by
/// Green's theorem: a = sum w / 2, (xc, yc) = sum w (p_i + p_j) / (6 a),
/// m20 = sum w (x_i^2 + x_i x_j + x_j^2) / 12, m02 alike,
/// m11 = sum w (x_i y_j + 2 x_i y_i + 2 x_j y_j + x_j y_i) / 24, w = x_i y_j - x_j y_i;
/// n20 = m20 / a - xc^2, n11 = m11 / a - xc yc, n02 = m02 / a - yc^2.
Vec5 polygon_moments(const Points2& p) {
  LD a = 0, sx = 0, sy = 0, m20 = 0, m11 = 0, m02 = 0;
  const Eigen::Index K = p.cols();
  for (Eigen::Index i = 0; i < K; ++i) {
    const LD xi = p(0, i), yi = p(1, i), xj = p(0, (i + 1) % K), yj = p(1, (i + 1) % K);
    const LD w = xi * yj - xj * yi;
    a += w, sx += w * (xi + xj), sy += w * (yi + yj);
    m20 += w * (xi * xi + xi * xj + xj * xj), m02 += w * (yi * yi + yi * yj + yj * yj);
    m11 += w * (xi * yj + 2 * xi * yi + 2 * xj * yj + xj * yi);
  }
  a /= 2, sx /= 6 * a, sy /= 6 * a, m20 /= 12 * a, m02 /= 12 * a, m11 /= 24 * a;
  Vec5 s;
  s << double(sx), double(sy), double(m20 - sx * sx), double(m11 - sx * sy), double(m02 - sy * sy);
  return s;
}

/// K image points of the circle, angle f_k = phase + 2 pi k / K (own basis, not sample()'s).
Points2 contour(const Circle& C, int K, double phase = 0, double span = 2 * M_PI) {
  const Vec3 n = C.N.normalized();
  const Vec3 e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  Points2 p(2, K);
  for (int k = 0; k < K; ++k) {
    const LD f = LD(phase) + LD(span) * k / K;
    const Vec3L X = C.X0.cast<LD>() + LD(C.R) * (std::cos(f) * e1.cast<LD>() + std::sin(f) * e2.cast<LD>());
    p.col(k) = (X.head<2>() / X.z()).cast<double>();
  }
  return p;
}

/// Random circle in front of the camera, its plane tilted up to ~60 deg from fronto-parallel.
Circle random_circle(Rng& rng) {
  Circle C;
  C.X0 = Vec3{rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(0.8, 3)};
  C.N = Vec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0.6, 1.2)};
  C.N *= rng.uniform(0.5, 2);
  C.R = rng.uniform(0.05, 0.3);
  return C;
}

}  // namespace

TEST_CASE("ellipse: fronto-parallel circle by hand", "[ellipse]") {
  // Centre (0.2, -0.1, 2), normal (0, 0, 1), radius 0.3: the image is the circle of
  // centre (X/Z, Y/Z) = (0.1, -0.05) and radius r/Z = 0.15; a disc of radius q has
  // mu20 = pi q^4 / 4, area pi q^2, so n20 = n02 = q^2 / 4 = 0.005625, n11 = 0.
  const Circle C{Vec3(0, 0, 1), Vec3(0.2, -0.1, 2), 0.3};
  const Vec5 s = ellipse::project(C);
  CHECK(s[0] == Approx(0.1).epsilon(1e-15));
  CHECK(s[1] == Approx(-0.05).epsilon(1e-15));
  CHECK(s[2] == Approx(0.005625).epsilon(1e-14));
  CHECK(std::abs(s[3]) < 1e-17);
  CHECK(s[4] == Approx(0.005625).epsilon(1e-14));
  // The plane Z = 2: 1/Z = 0 x + 0 y + 0.5, for any length and sign of N.
  CHECK(ellipse::feature_plane(C) == Vec3(0, 0, 0.5));
  CHECK((ellipse::feature_plane({Vec3(0, 0, -3), C.X0, C.R}) - Vec3(0, 0, 0.5)).norm() < 1e-16);
  CHECK((ellipse::project({Vec3(0, 0, -3), C.X0, C.R}) - s).norm() < 1e-16);
}

TEST_CASE("ellipse: ViSP example servoSimuCircle2DCamVelocity at cMod, by hand", "[ellipse]") {
  // Circle (0, 0, 1, 0, 0, 0, 0.1), cMod = translation (0, 0, 1): Z = 1, r = 0.1:
  // xc = yc = 0, n20 = n02 = 0.01/4, n11 = 0; 1/Z = 1 (A = B = 0, C = 1).
  const Circle o{Vec3(0, 0, 1), Vec3::Zero(), 0.1};
  const Circle c = ellipse::change_frame(SE3(Mat3::Identity(), Vec3(0, 0, 1)), o);
  const Vec5 s = ellipse::project(c);
  Vec5 e;
  e << 0, 0, 0.0025, 0, 0.0025;
  CHECK((s - e).norm() < 1e-17);
  const Vec3 abc = ellipse::feature_plane(c);
  CHECK(abc == Vec3(0, 0, 1));
  // Kinematics by hand: xc = X/Z gives -1/Z for vx; n20 = r^2/(4 Z^2) gives r^2/(2 Z^3) = 0.005
  // for vz (Z' = Z - vz t); the remaining entries from ViSP's rows with A = B = 0, C = 1.
  const Mat56 L = ellipse::interaction(s, abc);
  Mat56 E;
  E << -1, 0, 0, 0, -1.01, 0,  //
      0, -1, 0, 1.01, 0, 0,    //
      0, 0, 0.005, 0, 0, 0,    //
      0, 0, 0, 0, 0, 0,        //
      0, 0, 0.005, 0, 0, 0;
  CHECK((L - E).norm() < 1e-16);
}

TEST_CASE("ellipse: change_frame moves the circle rigidly", "[ellipse]") {
  Rng rng(56, 0);
  for (int i = 0; i < 10; ++i) {
    const Vec3 tu{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    const Vec3 t{rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(1, 3)};
    const SE3 cMo(rotation::from_thetau(tu), t);
    const Vec3 N{rng.normal(), rng.normal(), rng.normal()};
    const Circle o{N, Vec3(rng.uniform(-0.2, 0.2), 0.1, -0.1), 0.15};
    const Circle c = ellipse::change_frame(cMo, o);
    // Points of the object-frame circle, moved, lie on the camera-frame circle.
    Points3 X(3, 9);
    ellipse::sample(o, X, 0.2);
    for (int k = 0; k < 9; ++k) {
      const Vec3 Y = cMo.act(X.col(k));
      CHECK(std::abs((Y - c.X0).norm() - c.R) < 1e-14);
      CHECK(std::abs(c.N.dot(Y - c.X0)) < 1e-14 * c.N.norm());
    }
  }
}

TEST_CASE("ellipse: the plane 1/Z = A x + B y + C by hand", "[ellipse]") {
  // The plane Z = 1 + X through (0, 0, 1), normal (-1, 0, 1): Z (1 - x) = 1, so
  // 1/Z = -x + 1: (A, B, C) = (-1, 0, 1).
  const Circle C{Vec3(-1, 0, 1), Vec3(0, 0, 1), 0.2};
  CHECK((ellipse::feature_plane(C) - Vec3(-1, 0, 1)).norm() < 1e-16);
  // Points of the circle (X/Z, Y/Z) satisfy it.
  const Points2 p = contour(C, 16);
  for (int k = 0; k < 16; ++k) {
    const double x = p(0, k);
    CHECK(std::abs(1.0 / (1 - x) - (1 + x / (1 - x))) < 1e-14);  // Z = 1 + X, X = x Z
  }
}

TEST_CASE("ellipse: projection equals the independent conic and the contour's moments", "[ellipse]") {
  Rng rng(51, 0);
  for (int i = 0; i < 30; ++i) {
    const Circle C = random_circle(rng);
    INFO("N = " << C.N.transpose() << ", X0 = " << C.X0.transpose() << ", R = " << C.R);
    const Vec5 s = ellipse::project(C);
    REQUIRE(s.allFinite());
    const Vec5 f = features(C.X0.cast<LD>(), C.N.cast<LD>(), LD(C.R)).cast<double>();
    CHECK((s - f).norm() < 1e-13 * (1 + f.norm()));
    // Polygon of N vertices on the contour: error c/N^2 + O(N^-4); Richardson with N and 2N.
    const Vec5 a = polygon_moments(contour(C, 2048)), b = polygon_moments(contour(C, 4096));
    const Vec5 g = (4 * b - a) / 3;
    CHECK((s.head<2>() - g.head<2>()).norm() < 1e-11);
    CHECK((s.tail<3>() - g.tail<3>()).norm() < 1e-11 * (1 + s.tail<3>().norm()));
    // The circle's centre does not image to the ellipse's centre unless fronto-parallel.
    CHECK((s.head<2>() - C.X0.head<2>() / C.X0.z()).norm() > 1e-6);
  }
}

TEST_CASE("ellipse: interaction matrix matches numeric differentiation of the projection", "[ellipse]") {
  Rng rng(52, 0);
  const LD h = 1e-6L;
  std::vector<Circle> circles = {{Vec3(0, 0, 1), Vec3(0.1, 0.2, 2), 0.1},
                                 {Vec3(0.3, -0.5, 1), Vec3(-0.2, 0.1, 1), 0.2}};
  for (int i = 0; i < 20; ++i) circles.push_back(random_circle(rng));
  for (const Circle& C : circles) {
    INFO("N = " << C.N.transpose() << ", X0 = " << C.X0.transpose() << ", R = " << C.R);
    const Vec5 s = ellipse::project(C);
    const Mat56 L = ellipse::interaction(s, ellipse::feature_plane(C));
    for (int j = 0; j < 6; ++j) {
      const Twist v = Twist::Unit(j);
      const Vec5L d = (moved_features(C, v, h) - moved_features(C, v, -h)) / (2 * h);
      INFO("column " << j);
      for (int r = 0; r < 5; ++r) {
        INFO("row " << r << ": L = " << L(r, j) << ", numeric " << double(d[r]));
        CHECK(std::abs(L(r, j) - d[r]) < 1e-8L * (1 + std::abs(d[r])));
      }
    }
    Twist v;
    v << 0.3, -0.1, 0.25, -0.4, 0.6, 0.2;
    const Vec5L d = (moved_features(C, v, h) - moved_features(C, v, -h)) / (2 * h);
    CHECK(((L * v).cast<LD>() - d).norm() < 1e-8L * (1 + d.norm()));
  }
}

TEST_CASE("ellipse: conic fit of exact contour points equals the projection", "[ellipse]") {
  Rng rng(53, 0);
  for (int i = 0; i < 30; ++i) {
    const Circle C = random_circle(rng);
    INFO("N = " << C.N.transpose() << ", X0 = " << C.X0.transpose() << ", R = " << C.R);
    const Vec5 s = ellipse::project(C);
    for (const int K : {5, 6, 12, 100}) {
      INFO("K = " << K);
      const Vec5 f = ellipse::fit(contour(C, K, rng.uniform(0, 6)));
      CHECK((f - s).norm() < 1e-12 * (1 + s.norm()));
    }
    // Half the contour, and sample_image()'s points.
    CHECK((ellipse::fit(contour(C, 40, 0.3, M_PI)) - s).norm() < 1e-12);
    Points2 p(2, 36);
    ellipse::sample_image(C, p, 0.1);
    CHECK((ellipse::fit(p) - s).norm() < 1e-12);
    // The fitted conic is ViSP's up to scale: every point of the contour is on it.
    const Vec6 K = ellipse::fit_conic(p);
    CHECK(K[0] + K[1] == Approx(2).epsilon(1e-15));
    const Points2 q = contour(C, 7, 1.0);
    for (int k = 0; k < 7; ++k) {
      const double x = q(0, k), y = q(1, k);
      CHECK(std::abs(K[0] * x * x + K[1] * y * y + 2 * K[2] * x * y + 2 * K[3] * x + 2 * K[4] * y + K[5]) < 1e-12);
    }
  }
  // Translated and scaled image coordinates: the whitening keeps it exact.
  const Circle C{Vec3(0.2, 0.9, 1), Vec3(0.1, -0.05, 5), 0.01};  // small, oblique: ~7e-4 wide
  const Vec5 s = ellipse::project(C);
  const Vec5 f = ellipse::fit(contour(C, 30));
  CHECK((f.head<2>() - s.head<2>()).norm() < 1e-13);
  CHECK((f.tail<3>() - s.tail<3>()).norm() < 1e-9 * s.tail<3>().norm());
  // Fewer than 5 points, or collinear points: NaN.
  CHECK_FALSE(ellipse::fit(contour(C, 4)).allFinite());
  Points2 line(2, 6);
  line << 0, 1, 2, 3, 4, 5, 0, 2, 4, 6, 8, 10;
  CHECK_FALSE(ellipse::fit(line).allFinite());
}

TEST_CASE("ellipse: conic fit of noisy contour points is close to the projection", "[ellipse]") {
  Rng rng(54, 0);
  for (int i = 0; i < 20; ++i) {
    const Circle C = random_circle(rng);
    Points2 p = contour(C, 200);
    const double sigma = 1e-5;
    for (int k = 0; k < p.cols(); ++k) p.col(k) += Vec2{rng.normal(0, sigma), rng.normal(0, sigma)};
    const Vec5 s = ellipse::project(C), f = ellipse::fit(p);
    INFO("s = " << s.transpose() << "\nf = " << f.transpose());
    REQUIRE(f.allFinite());
    CHECK((f.head<2>() - s.head<2>()).norm() < 10 * sigma);
    // n_ij ~ a^2 / 4: an error of sigma on the semi-axis a moves them by ~ a sigma / 2.
    CHECK((f.tail<3>() - s.tail<3>()).norm() < 10 * sigma * std::sqrt(s[2] + s[4]));
  }
}

TEST_CASE("ellipse: sample() spaces points evenly on the circle", "[ellipse]") {
  Rng rng(55, 0);
  for (int i = 0; i < 10; ++i) {
    const Circle C = random_circle(rng);
    const int K = 3 + i;
    Points3 X(3, K);
    ellipse::sample(C, X, 0.7);
    const Vec3 n = C.N.normalized();
    for (int k = 0; k < K; ++k) {
      CHECK(std::abs((X.col(k) - C.X0).norm() - C.R) < 1e-15);
      CHECK(std::abs(n.dot(X.col(k) - C.X0)) < 1e-15);
      // Chord between neighbours: 2 R sin(pi / K).
      CHECK(std::abs((X.col((k + 1) % K) - X.col(k)).norm() - 2 * C.R * std::sin(M_PI / K)) < 1e-15);
    }
    // sample_image() is their projection; phase shifts the start.
    Points2 p(2, K);
    ellipse::sample_image(C, p, 0.7);
    for (int k = 0; k < K; ++k) CHECK((p.col(k) - X.col(k).head<2>() / X(2, k)).norm() < 1e-15);
    Points3 Y(3, K);
    ellipse::sample(C, Y, 0.7 + 2 * M_PI / K);
    CHECK((Y.col(0) - X.col(1)).norm() < 1e-15);
  }
}

TEST_CASE("ellipse: degenerate circles give NaN where ViSP throws", "[ellipse]") {
  // Circle's plane through the optical centre (N . X0 = 0): the image is a segment.
  CHECK_FALSE(ellipse::project({Vec3(1, 0, 0), Vec3(0, 0, 2), 0.1}).allFinite());
  // Not an ellipse.
  Vec6 hyperbola;
  hyperbola << 1, -1, 0, 0, 0, -1;
  CHECK_FALSE(ellipse::from_conic(hyperbola).allFinite());
  // An ellipse given with the opposite sign: same features.
  Vec6 K;
  K << 2, 1, 0.3, -0.1, 0.2, -1;
  CHECK((ellipse::from_conic(K) - ellipse::from_conic(-3 * K)).norm() < 1e-15);
}
