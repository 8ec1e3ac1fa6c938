// The gpf's particle kernels: every instruction-set path this CPU runs gives
// the same bits on the same inputs (the normals included), and each agrees with a plain scalar
// reference (sequential long-double sums, std::exp). keep_spd's Cholesky
// pre-check returns exactly what the eigen-decomposition route returns.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <Eigen/Eigenvalues>

#include "../../lib/src/estimation/gpf_kernels.hpp"
#include "../../lib/src/estimation/point_filter.hpp"
#include "ibvs/estimation/point_model.hpp"
#include "ibvs/random/ziggurat.hpp"
#include "ibvs/random/rng.hpp"

namespace {

using namespace ibvs;
namespace gk = ibvs::gpf_kernels;

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

struct Out {
  std::vector<double> d0, d1, d2, lw, w, ww, sums;
  long best = -1;
  double mx = 0;
};

// A belief whose samples straddle the camera plane (some -inf likelihoods).
gk::Sample sample_of(bool cartesian) {
  gk::Sample q{0.02, 0.005, 0.015, -0.01, 0.004, cartesian ? 0.5 : 0.4, 0.05, -0.03, cartesian ? 0.6 : 0.9,
               0.052, -0.027, 2000, 2000, 1e-3};
  return q;
}

Out run(gk::Isa isa, bool cartesian, long M, const std::vector<double>& n, double a) {
  const gk::Table& t = gk::table(isa);
  Out o;
  o.d0.resize(M), o.d1.resize(M), o.d2.resize(M), o.lw.resize(M), o.w.resize(M), o.ww.resize(M);
  const gk::Sample q = sample_of(cartesian);
  o.mx = (cartesian ? t.sample_cartesian : t.sample_inverse_depth)(q, n.data(), M, o.d0.data(), o.d1.data(),
                                                                   o.d2.data(), o.lw.data(), &o.best);
  gk::Moments m{};
  t.weights_moments(o.lw.data(), o.d0.data(), o.d1.data(), o.d2.data(), M, o.mx, a, o.w.data(), &m);
  double W = 0, W2 = 0;
  t.weights(o.lw.data(), M, o.mx, a, o.ww.data(), &W, &W2);
  o.sums = {m.W, m.W2, m.s0, m.s1, m.s2, m.s00, m.s11, m.s22, m.s01, m.s02, m.s12, W, W2};
  return o;
}

std::vector<double> normals(long M, std::uint64_t seed) {
  Rng rng(seed, 3);
  std::vector<double> n(static_cast<std::size_t>(3 * M));
  ziggurat::fill_normal(rng, n.data(), 3 * M);
  return n;
}

}  // namespace

TEST_CASE("gpf kernels: every supported path gives the bits of the generic one", "[gpf][kernels]") {
  int paths = 0;
  for (int i = 0; i < gk::kIsas; ++i) paths += gk::supported(gk::Isa(i));
  INFO("paths on this CPU: " << paths << ", dispatched: " << gk::name(gk::best()));
  REQUIRE(gk::supported(gk::Isa::generic));
  for (bool cart : {false, true})
    for (long M : {1L, 2L, 3L, 4L, 5L, 6L, 7L, 9L, 31L, 200L, 203L, 1000L})
      for (double a : {1.0, 0.37, 1e-3}) {
        const auto n = normals(M, std::uint64_t(M) * 7 + cart);
        const Out ref = run(gk::Isa::generic, cart, M, n, a);
        // The particles' own normals (3 M of them, keyed as the gpf keys a stage).
        const std::uint64_t k0 = std::uint64_t(M) * 0x9e3779b9ULL + cart, k1 = std::uint64_t(a * 1e6);
        std::vector<double> nref(static_cast<std::size_t>(3 * M));
        gk::table(gk::Isa::generic).normals(k0, k1, nref.data(), 3 * M);
        for (int i = 1; i < gk::kIsas; ++i) {
          if (!gk::supported(gk::Isa(i))) continue;
          INFO("path " << gk::name(gk::Isa(i)) << " cartesian " << cart << " M " << M << " a " << a);
          std::vector<double> nn(nref.size());
          gk::table(gk::Isa(i)).normals(k0, k1, nn.data(), 3 * M);
          CHECK(same_bits(nn, nref));
          const Out o = run(gk::Isa(i), cart, M, n, a);
          CHECK(same_bits(o.d0, ref.d0));
          CHECK(same_bits(o.d1, ref.d1));
          CHECK(same_bits(o.d2, ref.d2));
          CHECK(same_bits(o.lw, ref.lw));
          CHECK(same_bits(o.w, ref.w));
          CHECK(same_bits(o.ww, ref.ww));
          CHECK(same_bits(o.sums, ref.sums));
          CHECK(o.best == ref.best);
          CHECK(same_bits(o.mx, ref.mx));
        }
      }
}

TEST_CASE("gpf kernels: the normals' sums of every path have the generic bits and the sums' values", "[gpf][kernels]") {
  for (long M : {1L, 2L, 3L, 4L, 5L, 6L, 7L, 9L, 31L, 200L, 203L, 1000L}) {
    const auto n = normals(M, std::uint64_t(M) * 13 + 5);
    double ref[9];
    gk::table(gk::Isa::generic).normal_sums(n.data(), M, ref);
    // Sequential long-double sums: the values, to round-off.
    long double S[9] = {};
    for (long j = 0; j < M; ++j) {
      const long double a = n[std::size_t(j)], b = n[std::size_t(M + j)], c = n[std::size_t(2 * M + j)];
      const long double t[9] = {a, b, c, a * a, b * b, c * c, a * b, a * c, b * c};
      for (int i = 0; i < 9; ++i) S[i] += t[i];
    }
    for (int i = 0; i < 9; ++i) {
      INFO("M " << M << " sum " << i);
      CHECK(ref[i] == Approx(double(S[i])).epsilon(1e-12).margin(1e-12 * double(M)));
    }
    for (int k = 1; k < gk::kIsas; ++k) {
      if (!gk::supported(gk::Isa(k))) continue;
      INFO("path " << gk::name(gk::Isa(k)) << " M " << M);
      double o[9];
      gk::table(gk::Isa(k)).normal_sums(n.data(), M, o);
      CHECK(std::memcmp(o, ref, sizeof o) == 0);
    }
  }
}

TEST_CASE("gpf kernels agree with a plain scalar reference", "[gpf][kernels]") {
  constexpr double inf = std::numeric_limits<double>::infinity();
  int behind = 0;
  for (int i = 0; i < gk::kIsas; ++i) {
    const gk::Isa isa = gk::Isa(i);
    if (!gk::supported(isa)) continue;
    for (bool cart : {false, true})
      for (long M : {1L, 3L, 8L, 203L, 1000L}) {
        INFO("path " << gk::name(isa) << " cartesian " << cart << " M " << M);
        const auto n = normals(M, std::uint64_t(M) + 11);
        const double a = 0.6;
        const Out o = run(isa, cart, M, n, a);
        const gk::Sample q = sample_of(cart);
        // The model written out once more, element by element.
        long best = 0;
        double mx = -inf;
        std::vector<double> lw(static_cast<std::size_t>(M));
        long double S[11] = {};
        for (long j = 0; j < M; ++j) {
          const double n0 = n[std::size_t(j)], n1 = n[std::size_t(M + j)], n2 = n[std::size_t(2 * M + j)];
          const double d0 = q.l00 * n0, d1 = q.l10 * n0 + q.l11 * n1, d2 = q.l20 * n0 + q.l21 * n1 + q.l22 * n2;
          REQUIRE(o.d0[std::size_t(j)] == Approx(d0).margin(1e-15));
          REQUIRE(o.d2[std::size_t(j)] == Approx(d2).margin(1e-15));
          double u, v;
          bool front;
          if (cart) {
            const double Z = q.m2 + d2;
            front = Z > q.min_depth;
            u = (q.m0 + d0) / Z, v = (q.m1 + d1) / Z;
          } else {
            front = q.m2 + d2 > 0;
            u = q.m0 + d0, v = q.m1 + d1;
          }
          const double l = front ? -0.5 * (std::pow((u - q.sx) * q.kx, 2) + std::pow((v - q.sy) * q.ky, 2)) : -inf;
          behind += !front;
          lw[std::size_t(j)] = l;
          if (front) REQUIRE(o.lw[std::size_t(j)] == Approx(l).epsilon(1e-12).margin(1e-9));
          else REQUIRE(o.lw[std::size_t(j)] == -inf);
          if (l > mx) mx = l, best = j;
        }
        REQUIRE(o.best == best);
        for (long j = 0; j < M; ++j) {
          // exp(-inf) is the clamped exp(-709.784), a tiny positive (Eigen's packet exp does the same).
          const double x = a * (o.lw[std::size_t(j)] - o.mx);
          if (x < -700) {
            REQUIRE(o.w[std::size_t(j)] > 0);
            REQUIRE(o.w[std::size_t(j)] < 1e-300);
          } else {
            REQUIRE(o.w[std::size_t(j)] == Approx(std::exp(x)).epsilon(1e-15).margin(0));
          }
          const long double wj = o.w[std::size_t(j)], d0 = o.d0[std::size_t(j)], d1 = o.d1[std::size_t(j)],
                            d2 = o.d2[std::size_t(j)];
          const long double t[11] = {wj, wj * wj, wj * d0, wj * d1, wj * d2, wj * d0 * d0,
                                     wj * d1 * d1, wj * d2 * d2, wj * d0 * d1, wj * d0 * d2, wj * d1 * d2};
          for (int k = 0; k < 11; ++k) S[k] += t[k];
        }
        long double scale[11];  // sum |terms| bounds the rounding of any order
        for (int k = 0; k < 11; ++k) scale[k] = 0;
        for (long j = 0; j < M; ++j) {
          const long double wj = o.w[std::size_t(j)];
          const long double d[3] = {o.d0[std::size_t(j)], o.d1[std::size_t(j)], o.d2[std::size_t(j)]};
          scale[0] += wj, scale[1] += wj * wj;
          for (int k = 0; k < 3; ++k) scale[2 + k] += wj * std::fabs(d[k]), scale[5 + k] += wj * d[k] * d[k];
          scale[8] += wj * std::fabs(d[0] * d[1]), scale[9] += wj * std::fabs(d[0] * d[2]);
          scale[10] += wj * std::fabs(d[1] * d[2]);
        }
        for (int k = 0; k < 11; ++k)
          REQUIRE(std::fabs(o.sums[std::size_t(k)] - double(S[k])) <= 4e-16 * double(M + 2) * double(scale[k]));
        REQUIRE(same_bits(o.sums[11], o.sums[0]));  // the ESS-only pass sums the same way
        REQUIRE(same_bits(o.sums[12], o.sums[1]));
      }
  }
  CHECK(behind > 0);  // the -inf branch was exercised
}

#if !defined(__FMA__) && !defined(__AVX__)
// In a plain x86-64 build Eigen's packet exp and sums are the SSE2 ones the
// kernels mirror: the former Eigen-expression code's bits are kept.
TEST_CASE("gpf kernels: the bits of Eigen's SSE2 exp and sum", "[gpf][kernels]") {
  for (long M : {1L, 2L, 3L, 6L, 10L, 200L, 1000L}) {
    INFO("M " << M);
    const auto n = normals(M, 5);
    const Out o = run(gk::Isa::generic, false, M, n, 0.8);
    Eigen::ArrayXd lw = Eigen::Map<const Eigen::ArrayXd>(o.lw.data(), M) - o.mx;
    const Eigen::ArrayXd w = (0.8 * lw).exp();
    const Eigen::Map<const Eigen::ArrayXd> d0(o.d0.data(), M), d1(o.d1.data(), M);
    REQUIRE(same_bits(std::vector<double>(w.data(), w.data() + M), o.w));
    CHECK(same_bits(w.sum(), o.sums[0]));
    CHECK(same_bits(w.square().sum(), o.sums[1]));
    CHECK(same_bits((w * d0).sum(), o.sums[2]));
    CHECK(same_bits((w * d0.square()).sum(), o.sums[5]));
    CHECK(same_bits((w * d0 * d1).sum(), o.sums[8]));
  }
}
#endif

TEST_CASE("gpf exp: within an ulp or two of std::exp over the weights' range", "[gpf][kernels]") {
  for (double x = -700.0; x <= 0; x += 0.0137) REQUIRE(gk::exp_fixed(x) == Approx(std::exp(x)).epsilon(1e-15));
  CHECK(gk::exp_fixed(0.0) == 1.0);
  CHECK(gk::exp_fixed(-std::numeric_limits<double>::infinity()) > 0);  // clamped, as Eigen's
}

TEST_CASE("keep_spd: the Cholesky pre-check returns make_spd's bits", "[gpf][kernels][spd]") {
  Rng rng(42, 0);
  int fast = 0, slow = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    // A random rotation times eigenvalues over many decades, some near the clamps
    // (rel 1e-12 of the largest, floor 1e-20, ceil 1e6), some negative.
    Eigen::Matrix3d A;
    for (int i = 0; i < 9; ++i) A.data()[i] = rng.normal();
    const Eigen::Matrix3d Q = A.householderQr().householderQ();
    const double big = std::pow(10.0, rng.uniform(-9, 6.5));
    Vec3 l(big, big * std::pow(10.0, rng.uniform(-14, 0)), big * std::pow(10.0, rng.uniform(-14, 0)));
    if (trial % 50 == 0) l[2] = -l[2];
    Mat3 C = Q * l.asDiagonal() * Q.transpose();
    if (trial % 3 == 0) C(0, 1) += 1e-17 * big;  // not exactly symmetric
    Mat3 a = C, b = C;
    const Mat3 fb = Mat3::Identity() * 1e-6;
    point_model::keep_spd(point_model::Param::inverse_depth, a, fb);
    point_model::make_spd(b, 1e-20, 1e6, 1e-12, fb);
    INFO("trial " << trial << " eigenvalues " << l.transpose());
    REQUIRE(std::memcmp(a.data(), b.data(), sizeof(Mat3)) == 0);
    (point_model::safely_inside(0.5 * (C + C.transpose()), 1e-20, 1e6, 1e-12) ? fast : slow)++;
  }
  // Both routes were taken (the test is not vacuous).
  CHECK(fast > 500);
  CHECK(slow > 100);
}
