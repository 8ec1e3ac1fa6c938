// The gpf's normal stream (gpf_kernels' normals: 16 xoshiro128++ lanes, Box-Muller
// in single precision with written-out log / sqrt / sin / cos): every path gives
// the generic path's bits, each draw is Box-Muller of its lane's words (checked
// against a scalar double-precision reference with libm),
// a fill is a prefix of any longer fill with the same key, and the draws are
// N(0, 1): mean, variance, chi-square and Kolmogorov-Smirnov against Phi, the
// tails, and no correlation between lanes, between the two halves of a pair or
// between fills. Every threshold is 5 to 6 standard errors of its statistic
// under N(0, 1) at the sample size used (false alarms below ~1e-6 per check).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "../../lib/src/estimation/gpf_kernels.hpp"
#include "ibvs/random/rng.hpp"

namespace {

using namespace ibvs;
namespace gk = ibvs::gpf_kernels;

std::vector<double> fill(gk::Isa isa, std::uint64_t k0, std::uint64_t k1, long n) {
  std::vector<double> v(static_cast<std::size_t>(n));
  gk::table(isa).normals(k0, k1, v.data(), n);
  return v;
}

double Phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// Fills of 600 (M = 200) keyed by a seeded Rng, as the gpf draws them.
std::vector<double> draws(long fills, long per_fill, std::uint64_t seed) {
  Rng rng(seed, 11);
  std::vector<double> out;
  out.reserve(static_cast<std::size_t>(fills * per_fill));
  std::vector<double> v(static_cast<std::size_t>(per_fill));
  for (long f = 0; f < fills; ++f) {
    const std::uint64_t k0 = rng.bits();
    const std::uint64_t k1 = rng.bits();
    gk::table(gk::Isa::generic).normals(k0, k1, v.data(), per_fill);
    out.insert(out.end(), v.begin(), v.end());
  }
  return out;
}

double corr(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  const double n = double(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i], sy += y[i], sxx += x[i] * x[i], syy += y[i] * y[i], sxy += x[i] * y[i];
  }
  const double cxy = sxy / n - (sx / n) * (sy / n);
  return cxy / std::sqrt((sxx / n - (sx / n) * (sx / n)) * (syy / n - (sy / n) * (sy / n)));
}

}  // namespace

TEST_CASE("gpf normals: every supported path gives the bits of the generic one", "[gpf][kernels][normals]") {
  Rng rng(5, 1);
  for (long n : {1L, 2L, 7L, 8L, 9L, 15L, 16L, 17L, 31L, 33L, 600L, 609L, 3000L, 3001L}) {
    const std::uint64_t k0 = rng.bits(), k1 = rng.bits();
    const auto ref = fill(gk::Isa::generic, k0, k1, n);
    for (double x : ref) REQUIRE(std::isfinite(x));
    for (int i = 1; i < gk::kIsas; ++i) {
      if (!gk::supported(gk::Isa(i))) continue;
      INFO("path " << gk::name(gk::Isa(i)) << " n " << n);
      const auto o = fill(gk::Isa(i), k0, k1, n);
      CHECK(std::memcmp(o.data(), ref.data(), ref.size() * sizeof(double)) == 0);
    }
  }
}

namespace {
// The stream as docs/gpf-kernels.md describes it, written independently, in double
// precision with libm: lane l's xoshiro128++ state from splitmix64's finalizer.
std::uint64_t ref_mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
std::uint32_t rotl(std::uint32_t x, int k) { return (x << k) | (x >> (32 - k)); }
struct RefLane {
  std::uint32_t s[4];
  RefLane(std::uint64_t k0, std::uint64_t k1, int l) {
    const std::uint64_t a = ref_mix(k0 + std::uint64_t(2 * l + 1) * 0x9e3779b97f4a7c15ULL);
    const std::uint64_t b = ref_mix(k1 + std::uint64_t(2 * l + 2) * 0x9e3779b97f4a7c15ULL);
    s[0] = std::uint32_t(a), s[1] = std::uint32_t(a >> 32), s[2] = std::uint32_t(b), s[3] = std::uint32_t(b >> 32);
  }
  std::uint32_t next() {
    const std::uint32_t out = rotl(s[0] + s[3], 7) + s[0], t = s[1] << 9;
    s[2] ^= s[0], s[3] ^= s[1], s[1] ^= s[2], s[0] ^= s[3], s[2] ^= t, s[3] = rotl(s[3], 11);
    return out;
  }
};
}  // namespace

TEST_CASE("gpf normals are Box-Muller of each lane's xoshiro128++ words", "[gpf][normals]") {
  const std::uint64_t k0 = 0x0123456789abcdefULL, k1 = 0xfedcba9876543210ULL;
  const long blocks = 40, n = 32 * blocks;
  const auto x = fill(gk::Isa::generic, k0, k1, n);
  double worst = 0;
  for (int l = 0; l < 16; ++l) {
    RefLane g(k0, k1, l);
    for (long k = 0; k < blocks; ++k) {
      const std::uint32_t a = g.next(), b = g.next();
      const double u = (double(a >> 1) + 0.5) / 2147483648.0;  // (0, 1)
      const double r = std::sqrt(-2 * std::log(u));
      const double t = 0.25 * M_PI * double((b >> 6) & 0x7fffff) / 8388608.0;
      double c = std::cos(t), s = std::sin(t);
      if (b >> 31) std::swap(c, s);
      if ((b >> 30) & 1) c = -c;
      if ((b >> 29) & 1) s = -s;
      // The kernel works in float: u rounded to 24 bits (relative 6e-8, so r within
      // 6e-8 / (2 r^2) relative), then a few float roundings.
      const double tol = 1e-6 * (1 + 1 / (r * r));
      const double gx = x[std::size_t(32 * k + l)], gy = x[std::size_t(32 * k + 16 + l)];
      worst = std::max(worst, std::abs(gx - r * c) / (std::abs(r) * tol + 1e-30));
      CHECK(std::abs(gx - r * c) <= r * tol);
      CHECK(std::abs(gy - r * s) <= r * tol);
    }
  }
  INFO("worst error in tolerances: " << worst);
  CHECK(worst <= 1);
}

TEST_CASE("gpf normals: the transform at the ends of its inputs", "[gpf][normals]") {
  // a >> 1 = 2^31 - 1 rounds to u = 1 (radius 0: the sqrt's start would overflow);
  // a = 0: u = 2^-32, the largest radius; b sweeps the swap and sign bits and f's ends.
  std::uint32_t a[16], b[16];
  double x[16], y[16];
  for (int l = 0; l < 16; ++l) {
    a[l] = l < 8 ? 0xffffffffu - std::uint32_t(l) : std::uint32_t(l - 8);
    b[l] = (std::uint32_t(l & 7) << 29) | (l & 8 ? 0x1fffffffu : 0u);
  }
  gk::box_muller_fixed(a, b, x, y);
  for (int l = 0; l < 16; ++l) {
    INFO("lane " << l);
    REQUIRE(std::isfinite(x[l]));
    REQUIRE(std::isfinite(y[l]));
    const double r = std::hypot(x[l], y[l]);
    if (l < 8) {
      CHECK(r == 0);
    } else {
      const double u = (double(a[l] >> 1) + 0.5) / 2147483648.0;
      CHECK(r == Approx(std::sqrt(-2 * std::log(u))).epsilon(1e-6));
    }
  }
}

TEST_CASE("gpf normals: a fill is a prefix of a longer one and depends on both key words", "[gpf][normals]") {
  const auto full = fill(gk::Isa::generic, 12345, 678, 1000);
  for (long n : {1L, 5L, 16L, 17L, 999L}) {
    const auto part = fill(gk::Isa::generic, 12345, 678, n);
    CHECK(std::equal(part.begin(), part.end(), full.begin()));
  }
  const auto other0 = fill(gk::Isa::generic, 12346, 678, 1000);
  const auto other1 = fill(gk::Isa::generic, 12345, 679, 1000);
  long same0 = 0, same1 = 0;
  for (std::size_t i = 0; i < full.size(); ++i) same0 += full[i] == other0[i], same1 += full[i] == other1[i];
  CHECK(same0 == 0);
  CHECK(same1 == 0);
  // The all-zero key is a valid key (the generator's state is never all zero).
  for (double x : fill(gk::Isa::generic, 0, 0, 100)) CHECK(std::isfinite(x));
}

TEST_CASE("gpf normals follow the standard normal distribution", "[gpf][normals]") {
  const long per_fill = 600, fills = 4000;  // N = 2.4e6 draws
  const auto x = draws(fills, per_fill, 2026);
  const double N = double(x.size());

  double s = 0, s2 = 0, s4 = 0, amax = 0;
  for (double v : x) s += v, s2 += v * v, s4 += v * v * v * v, amax = std::max(amax, std::abs(v));
  const double mean = s / N, var = s2 / N - mean * mean;
  // Standard errors: mean 1/sqrt(N), variance sqrt(2/N), fourth moment (3) sqrt(96/N).
  CHECK(std::abs(mean) < 5 / std::sqrt(N));
  CHECK(std::abs(var - 1) < 5 * std::sqrt(2 / N));
  CHECK(std::abs(s4 / N - 3) < 5 * std::sqrt(96 / N));
  // Box-Muller's radius from 52 bits: |x| <= sqrt(2 * 52 ln 2) = 8.49.
  CHECK(amax <= std::sqrt(2 * 52 * std::log(2.0)));

  // Tails: counts beyond 3, 4 and 4.5 sigma against N P(|x| > t), Poisson within 5 sd (+1).
  for (double t : {3.0, 4.0, 4.5}) {
    long c = 0;
    for (double v : x) c += std::abs(v) > t;
    const double e = N * std::erfc(t / std::sqrt(2.0));
    INFO("beyond " << t << ": " << c << " expected " << e);
    CHECK(std::abs(double(c) - e) < 5 * std::sqrt(e) + 1);
  }

  // Chi-square on 100 bins: edges every 0.1 sigma in [-4.9, 4.9] (98 inner bins) and the two tails.
  std::vector<double> edges;
  for (int i = -49; i <= 49; ++i) edges.push_back(0.1 * i);
  std::vector<long> count(edges.size() + 1, 0);
  for (double v : x) count[std::size_t(std::upper_bound(edges.begin(), edges.end(), v) - edges.begin())]++;
  double chi2 = 0;
  for (std::size_t b = 0; b < count.size(); ++b) {
    const double lo = b == 0 ? 0 : Phi(edges[b - 1]), hi = b == edges.size() ? 1 : Phi(edges[b]);
    const double e = N * (hi - lo);
    chi2 += (double(count[b]) - e) * (double(count[b]) - e) / e;
  }
  const double df = double(count.size() - 1);
  INFO("chi-square " << chi2 << " on " << df << " degrees of freedom");
  CHECK(chi2 < df + 6 * std::sqrt(2 * df));  // mean df, sd sqrt(2 df)

  // Kolmogorov-Smirnov: P(sqrt(N) D > 2.0) = 2 sum (-1)^(k-1) exp(-2 k^2 4) ~ 6.7e-4; 2.6: ~3e-6.
  auto sorted = x;
  std::sort(sorted.begin(), sorted.end());
  double D = 0;
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    const double F = Phi(sorted[i]);
    D = std::max({D, std::abs(F - double(i) / N), std::abs(double(i + 1) / N - F)});
  }
  INFO("KS sqrt(N) D = " << std::sqrt(N) * D);
  CHECK(std::sqrt(N) * D < 2.6);
}

TEST_CASE("gpf normals: lanes and pair halves and fills are uncorrelated", "[gpf][normals]") {
  const long per_fill = 600, fills = 4000;
  const auto x = draws(fills, per_fill, 77);
  // Pairs (a, b) at fixed offsets: a correlation's standard error is 1/sqrt(n).
  const auto check = [&](long off, long stride, const char* what) {
    std::vector<double> a, b, a2, b2;
    for (long f = 0; f < fills; ++f)
      for (long j = 0; j + off < per_fill; j += stride) {
        const double u = x[std::size_t(f * per_fill + j)], v = x[std::size_t(f * per_fill + j + off)];
        a.push_back(u), b.push_back(v), a2.push_back(u * u), b2.push_back(v * v);
      }
    const double lim = 5 / std::sqrt(double(a.size()));
    INFO(what << ": " << a.size() << " pairs");
    CHECK(std::abs(corr(a, b)) < lim);
    CHECK(std::abs(corr(a2, b2)) < lim);  // dependence a correlation of the values would miss
  };
  // A block of 32: lane l's pair at l and 16 + l.
  check(1, 32, "neighbouring lanes");
  check(15, 32, "lanes 0 and 15");
  check(16, 32, "the two halves of one Box-Muller pair");
  check(32, 32, "one lane, consecutive pairs");
  // Fill f against fill f + 1, element by element (keys from consecutive Rng words).
  std::vector<double> a, b;
  for (long f = 0; f + 1 < fills; ++f)
    for (long j = 0; j < per_fill; j += 3) a.push_back(x[std::size_t(f * per_fill + j)]), b.push_back(x[std::size_t((f + 1) * per_fill + j)]);
  CHECK(std::abs(corr(a, b)) < 5 / std::sqrt(double(a.size())));
}
