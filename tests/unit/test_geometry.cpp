// SO(3) / SE(3) exponential and logarithm, left Jacobian, rotation
// conversions. References are computed here independently: Rodrigues in long
// double with power series for the coefficients, a scaling-and-squaring
// Taylor matrix exponential of the 4x4 twist matrix, elementary rotation
// matrices built by hand, and ViSP's theta-u of the six-points start pose.
#include <catch2/catch.hpp>

#include <cmath>
#include <ios>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Dense>
#if __has_include(<unsupported/Eigen/MatrixFunctions>)
#include <unsupported/Eigen/MatrixFunctions>
#define IBVS_TEST_HAVE_MATRIX_FUNCTIONS 1
#endif

#include "ibvs/scenario/config.hpp"
#include "ibvs/geometry/rotation.hpp"
#include "ibvs/geometry/se3.hpp"
#include "ibvs/geometry/so3.hpp"
#include "ibvs/random/rng.hpp"
#include "support/cli.hpp"

using namespace ibvs;

namespace {

using LD = long double;
using Vec3L = Eigen::Matrix<LD, 3, 1>;
using Mat3L = Eigen::Matrix<LD, 3, 3>;
using Mat4L = Eigen::Matrix<LD, 4, 4>;

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr LD kPiL = 3.141592653589793238462643383279502884L;
constexpr double kDeg = M_PI / 180.0;

static_assert(std::numeric_limits<LD>::digits >= 64, "the references need extended precision");

Mat3L hat_l(const Vec3L& w) {
  Mat3L W;
  W << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return W;
}

/// sum_k (-1)^k t^{2k} / (2k + first)!  (first = 1: sin t/t, 2: (1-cos t)/t^2, 3: (t - sin t)/t^3).
LD series(LD t, int first) {
  LD fact = 1;
  for (int i = 2; i <= first; ++i) fact *= i;
  LD term = 1 / fact, sum = 0;
  for (int k = 0; k < 30; ++k) {
    sum += term;
    term *= -t * t / ((2 * k + first + 1) * (2 * k + first + 2));
  }
  return sum;
}
// Coefficients in extended precision: series below 1 (no cancellation, 30
// terms are far past 1e-19), cancellation-free closed forms above.
LD ref_sinc(LD t) { return t < 1 ? series(t, 1) : std::sin(t) / t; }
LD ref_mcosc(LD t) { return t < 1 ? series(t, 2) : 2 * std::pow(std::sin(t / 2), 2) / (t * t); }
LD ref_msinc(LD t) { return t < 1 ? series(t, 3) : (t - std::sin(t)) / (t * t * t); }

Mat3L ref_exp(const Vec3L& w) {
  const LD t = w.norm();
  const Mat3L W = hat_l(w);
  return Mat3L::Identity() + ref_sinc(t) * W + ref_mcosc(t) * W * W;
}
Mat3L ref_left_jacobian(const Vec3L& w) {
  const LD t = w.norm();
  const Mat3L W = hat_l(w);
  return Mat3L::Identity() + ref_mcosc(t) * W + ref_msinc(t) * W * W;
}

/// exp of a 4x4 matrix: Taylor series after scaling by 2^-s, then s squarings.
Mat4L expm_taylor(const Mat4L& M) {
  int s = 0;
  LD norm = M.cwiseAbs().rowwise().sum().maxCoeff();
  while (norm > 0.25L) norm /= 2, ++s;
  const Mat4L A = M / std::ldexp(LD(1), s);
  Mat4L E = Mat4L::Identity(), term = Mat4L::Identity();
  for (int k = 1; k < 30; ++k) {
    term = term * A / LD(k);
    E += term;
  }
  for (int i = 0; i < s; ++i) E = E * E;
  return E;
}

Mat4L twist_matrix(const Twist& xi) {
  Mat4L M = Mat4L::Zero();
  M.topLeftCorner<3, 3>() = hat_l(xi.tail<3>().cast<LD>());
  M.topRightCorner<3, 1>() = xi.head<3>().cast<LD>();
  return M;
}

Vec3 random_unit(Rng& rng) {
  Vec3 u(rng.normal(), rng.normal(), rng.normal());
  return u.normalized();
}

/// The axes the log must handle near pi: each coordinate axis, face and body diagonals.
std::vector<Vec3> special_axes() {
  std::vector<Vec3> a = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitX(),
                         Vec3(1, 1, 0),  Vec3(1, 0, -1), Vec3(0, -1, 1), Vec3(1, 1, 1),
                         Vec3(1, -1, 1), Vec3(-1, -1, 1), Vec3(-1, 2, -3), Vec3(1e-9, 1, 0)};
  for (auto& v : a) v.normalize();
  return a;
}

Mat3 Rx(double a) {
  Mat3 R;
  R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return R;
}
Mat3 Ry(double a) {
  Mat3 R;
  R << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return R;
}
Mat3 Rz(double a) {
  Mat3 R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}

/// Rotation matrix of a unit quaternion (w, x, y, z), written out by hand.
Mat3 quat_matrix(const Vec4& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  Mat3 R;
  R << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),  //
      2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),   //
      2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
  return R;
}

double wrap(double a) { return std::remainder(a, 2 * M_PI); }

double max_abs(const Mat3& A) { return A.cwiseAbs().maxCoeff(); }

}  // namespace

TEST_CASE("so3 coefficients match extended-precision series at every angle", "[geometry]") {
  // Below 0.2 msinc uses its series (relative error a few eps); above, the
  // direct formula cancels: (t - sin t)/t^3 loses a factor ~6/t^2 < 150.
  for (double t = 1e-12; t < 3.2; t *= 1.37) {
    INFO("t = " << t);
    const LD tl = t;
    CHECK(std::abs(so3::sinc(t) - ref_sinc(tl)) <= 2 * kEps * ref_sinc(tl));
    CHECK(std::abs(so3::mcosc(t) - ref_mcosc(tl)) <= 4 * kEps * ref_mcosc(tl));
    const double msinc_tol = t < 0.2 ? 4 * kEps : 200 * kEps;
    CHECK(std::abs(so3::msinc(t) - ref_msinc(tl)) <= msinc_tol * ref_msinc(tl));
  }
  CHECK(so3::sinc(0) == 1.0);
  CHECK(so3::mcosc(0) == 0.5);
  CHECK(so3::msinc(0) == Approx(1.0 / 6.0).epsilon(1e-15));
}

TEST_CASE("so3 exp and log keep full relative accuracy at tiny angles", "[geometry]") {
  Rng rng(11, 0);
  for (double t = 1e-8; t <= 1e-3 * 1.0001; t *= 1.8) {
    for (int rep = 0; rep < 8; ++rep) {
      // rep 0: an axis with a zero component, where the off-diagonal entries
      // are pure (1 - cos t)/t^2 terms and a naive formula loses them.
      const Vec3 u = rep == 0 ? Vec3(1, 1, 0).normalized() : random_unit(rng);
      const Vec3 w = t * u;
      INFO("w = " << w.transpose());
      const Mat3 R = so3::exp(w);
      const Mat3L Rref = ref_exp(w.cast<LD>());
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          const LD ref = Rref(i, j);
          // Off-diagonal entries are small numbers, each with all its digits;
          // the diagonal ones are 1 - O(t^2), good to half an ulp of 1.
          const LD tol = i == j ? LD(kEps) : 4 * kEps * std::abs(ref);
          CHECK(std::abs(R(i, j) - ref) <= tol);
        }
      const Vec3 w2 = so3::log(R);
      CHECK((w2 - w).norm() <= 1e-15 * t);
      // Against the exactly rounded rotation as well.
      const Mat3 Rd = Rref.cast<double>();
      CHECK((so3::log(Rd) - w).norm() <= 1e-15 * t);
    }
  }
  CHECK(so3::log(Mat3::Identity()).norm() == 0.0);
  CHECK(so3::exp(Vec3::Zero()) == Mat3::Identity());
}

TEST_CASE("so3 exp is a rotation and log inverts it at random angles", "[geometry]") {
  Rng rng(12, 0);
  for (int rep = 0; rep < 500; ++rep) {
    const double t = rng.uniform(0, M_PI * (1 - 1e-9));
    const Vec3 w = t * random_unit(rng);
    INFO("w = " << w.transpose());
    const Mat3 R = so3::exp(w);
    const double orth = max_abs(R.transpose() * R - Mat3::Identity()), det = std::abs(R.determinant() - 1);
    const double err = max_abs(R - ref_exp(w.cast<LD>()).cast<double>());
    INFO(std::scientific << "|R^T R - I| " << orth << ", |det - 1| " << det << ", |R - Rref| " << err);
    // Rodrigues in double: the W^2 term has entries up to t^2 ~ 10 before
    // scaling by (1 - cos t)/t^2, so each entry carries a few ulp.
    CHECK(orth < 16 * kEps);
    CHECK(det < 16 * kEps);
    CHECK(err < 16 * kEps);
    CHECK((so3::log(R) - w).norm() < 1e-14);
  }
}

TEST_CASE("so3 log stays right near and at pi", "[geometry]") {
  const double c_switch = std::acos(-0.9);  // where so3::log changes method
  for (const Vec3& u : special_axes()) {
    for (LD theta : {0.999999L * kPiL, (1 - 1e-12L) * kPiL, LD(c_switch) - 1e-9L, LD(c_switch) + 1e-9L,
                     LD(3.0)}) {
      INFO("u = " << u.transpose() << ", theta = " << double(theta));
      const Mat3 R = ref_exp(theta * u.cast<LD>()).cast<double>();
      const Vec3 w = so3::log(R);
      CHECK((w - double(theta) * u).norm() < 1e-14);
    }
    // Exactly pi (long double pi, and the double M_PI): u and -u are both right.
    for (LD theta : {kPiL, LD(M_PI)}) {
      INFO("u = " << u.transpose() << ", theta = pi, " << double(theta));
      const Mat3 R = ref_exp(theta * u.cast<LD>()).cast<double>();
      const Vec3 w = so3::log(R);
      CHECK(std::abs(w.norm() - M_PI) < 1e-14);
      CHECK(std::min((w - M_PI * u).norm(), (w + M_PI * u).norm()) < 1e-14);
      CHECK(max_abs(so3::exp(w) - R) < 1e-14);
    }
  }
}

TEST_CASE("se3 exp matches the matrix exponential of the twist matrix", "[geometry]") {
  Rng rng(13, 0);
  std::vector<Twist> xis;
  for (int rep = 0; rep < 200; ++rep) {
    Twist xi;
    xi.head<3>() = rng.uniform(0, 3) * random_unit(rng);
    xi.tail<3>() = rng.uniform(0, 3.1) * random_unit(rng);
    xis.push_back(xi);
  }
  Twist screw;  // w parallel to v: a screw along the axis, translation = v
  screw << 0.3, -0.2, 0.5, 0.6, -0.4, 1.0;
  xis.push_back(screw);
  Twist pure_t;
  pure_t << 0.1, 2, -3, 0, 0, 0;
  xis.push_back(pure_t);

  for (const Twist& xi : xis) {
    INFO("xi = " << xi.transpose());
    const Mat4 M = SE3::exp(xi).matrix();
    const Mat4L E = expm_taylor(twist_matrix(xi));
    CHECK((M.cast<LD>() - E).cwiseAbs().maxCoeff() < 1e-14L * (1 + xi.norm()));
#ifdef IBVS_TEST_HAVE_MATRIX_FUNCTIONS
    const Mat4 Ed = twist_matrix(xi).cast<double>().exp();
    CHECK((M - Ed).cwiseAbs().maxCoeff() < 1e-13 * (1 + xi.norm()));
#endif
  }
  CHECK((SE3::exp(screw).translation() - screw.head<3>()).norm() < 1e-15);
  CHECK(SE3::exp(pure_t).translation() == pure_t.head<3>());
  CHECK(SE3::exp(pure_t).rotation() == Mat3::Identity());
}

TEST_CASE("se3 exp and log at tiny angles keep relative accuracy", "[geometry]") {
  Rng rng(14, 0);
  for (double t = 1e-8; t <= 1e-3 * 1.0001; t *= 1.8) {
    for (int rep = 0; rep < 6; ++rep) {
      Twist xi;
      xi.head<3>() = rng.uniform(0.1, 2) * random_unit(rng);
      xi.tail<3>() = t * random_unit(rng);
      INFO("xi = " << xi.transpose());
      const SE3 T = SE3::exp(xi);
      const Vec3L tref = ref_left_jacobian(xi.tail<3>().cast<LD>()) * xi.head<3>().cast<LD>();
      CHECK(std::abs(LD((T.translation().cast<LD>() - tref).norm())) <= 1e-15L * tref.norm());
      const Twist back = T.log();
      CHECK((back.head<3>() - xi.head<3>()).norm() <= 1e-15 * xi.head<3>().norm());
      CHECK((back.tail<3>() - xi.tail<3>()).norm() <= 1e-15 * t);
    }
  }
}

TEST_CASE("se3 log inverts exp at random twists", "[geometry]") {
  Rng rng(15, 0);
  for (int rep = 0; rep < 300; ++rep) {
    Twist xi;
    xi.head<3>() = rng.uniform(0, 2) * random_unit(rng);
    xi.tail<3>() = rng.uniform(0, 3.0) * random_unit(rng);
    INFO("xi = " << xi.transpose());
    CHECK((SE3::exp(xi).log() - xi).norm() < 1e-13);
  }
}

TEST_CASE("left Jacobian matches numeric differentiation of exp", "[geometry]") {
  // J_l(w) d = d/dh log(exp(w + h d) exp(w)^-1) at h = 0. Central differences
  // in long double on the reference exp; the small rotation's log is
  // asin(|a|) a/|a| with a the vee of its antisymmetric part.
  auto small_log = [](const Mat3L& D) {
    const Vec3L a(0.5L * (D(2, 1) - D(1, 2)), 0.5L * (D(0, 2) - D(2, 0)), 0.5L * (D(1, 0) - D(0, 1)));
    const LD s = a.norm();
    return s == 0 ? a : Vec3L(a * (std::asin(s) / s));
  };
  Rng rng(16, 0);
  std::vector<Vec3> ws = {Vec3::Zero(), Vec3(1e-8, -2e-8, 5e-9), Vec3(0, 0, 0.19999), Vec3(0.2, 0, 0)};
  for (int rep = 0; rep < 30; ++rep) ws.push_back(rng.uniform(0, 3.0) * random_unit(rng));
  const LD h = 1e-6L;
  for (const Vec3& w : ws) {
    INFO("w = " << w.transpose());
    const Mat3L Rinv = ref_exp(w.cast<LD>()).transpose();
    Mat3L J;
    for (int j = 0; j < 3; ++j) {
      const Vec3L d = Vec3L::Unit(j);
      const Vec3L fp = small_log(ref_exp(w.cast<LD>() + h * d) * Rinv);
      const Vec3L fm = small_log(ref_exp(w.cast<LD>() - h * d) * Rinv);
      J.col(j) = (fp - fm) / (2 * h);
    }
    const Mat3 Jl = so3::left_jacobian(w);
    CHECK((Jl.cast<LD>() - J).cwiseAbs().maxCoeff() < 1e-9L);
    CHECK(max_abs(Jl * so3::left_jacobian_inverse(w) - Mat3::Identity()) < 4e-15);
    CHECK(max_abs(so3::left_jacobian_inverse(w) * Jl - Mat3::Identity()) < 4e-15);
    const Mat3L Jinv_ref = ref_left_jacobian(w.cast<LD>()).inverse();
    CHECK((so3::left_jacobian_inverse(w).cast<LD>() - Jinv_ref).cwiseAbs().maxCoeff() < 4e-15L);
  }
}

TEST_CASE("rpy follows R = Rz(yaw) Ry(pitch) Rx(roll) and round-trips", "[geometry]") {
  Rng rng(17, 0);
  for (int rep = 0; rep < 300; ++rep) {
    const Vec3 rpy(rng.uniform(-M_PI, M_PI), rng.uniform(-M_PI / 2 + 1e-3, M_PI / 2 - 1e-3),
                   rng.uniform(-M_PI, M_PI));
    INFO("rpy = " << rpy.transpose());
    const Mat3 R = rotation::from_rpy(rpy);
    CHECK(max_abs(R - Rz(rpy.z()) * Ry(rpy.y()) * Rx(rpy.x())) < 4 * kEps);
    const Vec3 back = rotation::to_rpy(R);
    CHECK((back - rpy).norm() < 1e-11);
  }
  // One elementary rotation at a time: roll about x, pitch about y, yaw about z.
  CHECK(max_abs(rotation::from_rpy(Vec3(0.3, 0, 0)) - Rx(0.3)) < 4 * kEps);
  CHECK(max_abs(rotation::from_rpy(Vec3(0, 0.3, 0)) - Ry(0.3)) < 4 * kEps);
  CHECK(max_abs(rotation::from_rpy(Vec3(0, 0, 0.3)) - Rz(0.3)) < 4 * kEps);
}

TEST_CASE("rpy at the gimbal lock keeps the rotation", "[geometry]") {
  // Ry(+pi/2): R depends on roll - yaw only, Ry(-pi/2): on roll + yaw (worked
  // out from the elementary matrices). to_rpy sets roll to 0.
  Rng rng(18, 0);
  for (int rep = 0; rep < 50; ++rep) {
    for (double sign : {1.0, -1.0}) {
      const Vec3 rpy(rng.uniform(-M_PI, M_PI), sign * M_PI / 2, rng.uniform(-M_PI, M_PI));
      INFO("rpy = " << rpy.transpose());
      const Mat3 R = rotation::from_rpy(rpy);
      const Vec3 back = rotation::to_rpy(R);
      CHECK(std::abs(back.x()) < 1e-12);
      CHECK(std::abs(back.y() - sign * M_PI / 2) < 1e-7);
      const double expected_yaw = sign > 0 ? rpy.z() - rpy.x() : rpy.z() + rpy.x();
      CHECK(std::abs(wrap(back.z() - expected_yaw)) < 1e-12);
      CHECK(max_abs(rotation::from_rpy(back) - R) < 1e-12);
    }
  }
}

TEST_CASE("rpy just off the gimbal lock keeps the rotation", "[geometry]") {
  // Near the lock only roll - yaw (pitch +pi/2) is well determined by R; a
  // backward-stable to_rpy still reproduces R to a few ulp. Computing roll
  // and yaw each from entries of size cos(pitch) makes the error eps/cos(pitch).
  for (double off : {1e-4, 1e-7, 1e-9, 2e-10}) {
    for (double p : {M_PI / 2 - off, -M_PI / 2 + off}) {
      const Mat3 R = rotation::from_rpy(Vec3(0.4, p, -1.1));
      const double err = max_abs(rotation::from_rpy(rotation::to_rpy(R)) - R);
      INFO("pitch = " << (p > 0 ? "pi/2 - " : "-pi/2 + ") << off << std::scientific << ": |R' - R| = " << err);
      CHECK(err < 1e-14);
    }
  }
}

TEST_CASE("quaternions: hand-written matrix, sign, normalization, theta-u", "[geometry]") {
  Rng rng(19, 0);
  for (int rep = 0; rep < 300; ++rep) {
    Vec4 q(rng.normal(), rng.normal(), rng.normal(), rng.normal());
    q.normalize();
    INFO("q = " << q.transpose());
    const Mat3 R = quat_matrix(q);
    CHECK(max_abs(rotation::from_quaternion(q) - R) < 8 * kEps);
    CHECK(max_abs(rotation::from_quaternion(-q) - R) < 8 * kEps);
    CHECK(max_abs(rotation::from_quaternion(3.7 * q) - R) < 8 * kEps);  // non-unit input
    CHECK(max_abs(rotation::from_quaternion(1e-3 * q) - R) < 8 * kEps);
    const Vec4 back = rotation::to_quaternion(R);
    CHECK(back[0] >= 0);
    CHECK(std::abs(back.norm() - 1) < 4 * kEps);
    const Vec4 expected = q[0] < 0 ? Vec4(-q) : q;  // w < 0 is flipped
    CHECK((back - expected).norm() < 1e-14);
    // q = (cos(theta/2), sin(theta/2) u) against theta-u.
    const double theta = 2 * std::atan2(q.tail<3>().norm(), q[0]);
    const Vec3 u = q.tail<3>().normalized();
    CHECK(max_abs(rotation::from_thetau(theta * u) - R) < 1e-14);
  }
  // Half turn: w = 0 and both signs of the vector part are the same rotation.
  for (const Vec3& u : special_axes()) {
    const Vec4 q = rotation::to_quaternion(rotation::from_thetau(M_PI * u));
    CHECK(std::abs(q[0]) < 1e-15);
    CHECK(std::min((q.tail<3>() - u).norm(), (q.tail<3>() + u).norm()) < 1e-14);
  }
  CHECK(rotation::to_quaternion(Mat3::Identity()) == Vec4(1, 0, 0, 0));
}

TEST_CASE("theta-u, rpy and quaternion describe the same rotations", "[geometry]") {
  Rng rng(20, 0);
  for (int rep = 0; rep < 200; ++rep) {
    const Vec3 tu = rng.uniform(0, M_PI - 1e-6) * random_unit(rng);
    const Mat3 R = rotation::from_thetau(tu);
    CHECK((rotation::to_thetau(rotation::from_rpy(rotation::to_rpy(R))) - tu).norm() < 1e-11);
    CHECK((rotation::to_thetau(rotation::from_quaternion(rotation::to_quaternion(R))) - tu).norm() < 1e-11);
  }
}

TEST_CASE("six-points start pose: rpy (-15, 25, 30) deg gives ViSP's theta-u", "[geometry]") {
  // The first row of ViSP's trace holds the theta-u ViSP computed for this pose.
  const auto rows = test::parse_csv(test::read_file(test::data_path("visp/six-points.trace.csv")));
  REQUIRE(rows.size() > 1);
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < rows[0].size(); ++i) col[rows[0][i]] = i;
  const Vec3 tu_visp(std::stod(rows[1].at(col.at("tux"))), std::stod(rows[1].at(col.at("tuy"))),
                     std::stod(rows[1].at(col.at("tuz"))));
  const Vec3 tu = rotation::to_thetau(rotation::from_rpy(Vec3(-15, 25, 30) * kDeg));
  CHECK((tu - tu_visp).norm() < 1e-13);
  CHECK(max_abs(Rz(30 * kDeg) * Ry(25 * kDeg) * Rx(-15 * kDeg) - rotation::from_thetau(tu_visp)) < 1e-13);

  // And through the config loader, whose desired pose is a non-unit quaternion.
  const Config c = config::load(test::data_path("visp/six-points.json"));
  CHECK((c.cMo.thetau() - tu_visp).norm() < 1e-13);
  CHECK((c.cMo.translation() - Vec3(-0.1, 0.1, 1.2)).norm() == 0);
  const Vec4 q = Vec4(0.995, 0.03, -0.04, 0.08).normalized();
  CHECK(max_abs(c.cdMo.rotation() - quat_matrix(q)) < 8 * kEps);
}

TEST_CASE("se3 compose, inverse and act are consistent", "[geometry]") {
  Rng rng(21, 0);
  auto random_pose = [&] {
    Twist xi;
    xi.head<3>() = rng.uniform(0, 2) * random_unit(rng);
    xi.tail<3>() = rng.uniform(0, 3) * random_unit(rng);
    return SE3::exp(xi);
  };
  for (int rep = 0; rep < 100; ++rep) {
    const SE3 A = random_pose(), B = random_pose(), C = random_pose();
    const Vec3 X(rng.normal(), rng.normal(), rng.normal());
    CHECK(((A * B).matrix() - A.matrix() * B.matrix()).cwiseAbs().maxCoeff() < 1e-14);
    CHECK((((A * B) * C).matrix() - (A * (B * C)).matrix()).cwiseAbs().maxCoeff() < 1e-14);
    CHECK(((A * A.inverse()).matrix() - Mat4::Identity()).cwiseAbs().maxCoeff() < 1e-14);
    CHECK(((A.inverse() * A).matrix() - Mat4::Identity()).cwiseAbs().maxCoeff() < 1e-14);
    CHECK(((A * B).inverse().matrix() - (B.inverse() * A.inverse()).matrix()).cwiseAbs().maxCoeff() < 1e-14);
    CHECK(((A * B).act(X) - A.act(B.act(X))).norm() < 1e-14);
    CHECK((A.inverse().act(A.act(X)) - X).norm() < 1e-14);
    const Vec4 Xh(X.x(), X.y(), X.z(), 1);
    CHECK((A.act(X) - (A.matrix() * Xh).head<3>()).norm() < 1e-14);
    CHECK(A.matrix().row(3) == Eigen::RowVector4d(0, 0, 0, 1));
    CHECK((A.thetau() - so3::log(A.rotation())).norm() == 0);
  }
  CHECK(SE3::identity().matrix() == Mat4::Identity());
  // exp(xi) exp(-xi) = I and exp(s xi) exp(t xi) = exp((s + t) xi): one-parameter subgroup.
  Twist xi;
  xi << 0.3, -0.7, 0.2, 0.9, 0.1, -1.2;
  CHECK(((SE3::exp(xi) * SE3::exp(-xi)).matrix() - Mat4::Identity()).cwiseAbs().maxCoeff() < 1e-15);
  CHECK(((SE3::exp(0.3 * xi) * SE3::exp(0.5 * xi)).matrix() - SE3::exp(0.8 * xi).matrix()).cwiseAbs().maxCoeff() <
        1e-15);
}
