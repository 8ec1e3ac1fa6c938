// The gpf's normal stream: sixteen counter-keyed lanes, one fill per particle
// set. It lives with the other normal generators (rng.hpp's polar method,
// ziggurat.hpp) but is compiled inside lib/src/estimation/gpf_kernels.cpp, once
// per instruction set with the kernels' flags (no FMA contraction) and vector
// types (V2, V4, V8, bitcast, IBVS_INLINE), so that every path gives the same
// bits: that file includes it after those definitions, and nothing else may.
// Random-stream layout and its tests: docs/gpf-kernels.md, "The normal stream".
// ---- The particles' normals (docs/gpf-kernels.md, "The normal stream") ----
// Sixteen fixed lanes, each a xoshiro128++ generator (Blackman & Vigna 2018) keyed
// by the fill's two words through the splitmix64 finalizer; Box-Muller in single
// precision on every lane, its log, sqrt, sin and cos written out as +, -, *, /
// and bit moves, then widened to double (exactly). Each path runs the 16 lanes
// as chunks of its register width (4 on SSE2, 8 on AVX2, 16 on AVX-512): the same
// operations on every lane, so every path gives the same bits.
constexpr int kLanes = 16;

/// W of the 16 lanes as one vector (W = 4 on SSE2, 8 on AVX2, 16 on AVX-512: the
/// path's register width, so nothing spills): float, its bits, signed, half a
/// vector of floats, and W/2 doubles.
template <int W>
struct NL {
  typedef float F __attribute__((vector_size(4 * W)));
  typedef std::uint32_t U __attribute__((vector_size(4 * W)));
  typedef std::int32_t I __attribute__((vector_size(4 * W)));
  typedef float H __attribute__((vector_size(2 * W)));
  using D = std::conditional_t<W == 4, V2, std::conditional_t<W == 8, V4, V8>>;
};

template <class T, class E>
IBVS_INLINE T splat(E x) {
  T v;
  for (unsigned i = 0; i < sizeof v / sizeof x; ++i) v[i] = x;
  return v;
}
template <class U>
IBVS_INLINE U rotl(U x, int k) { return (x << k) | (x >> (32 - k)); }
template <class F, class U>
IBVS_INLINE F fselect(U m, F a, F b) { return bitcast<F>((m & bitcast<U>(a)) | (~m & bitcast<U>(b))); }

/// The splitmix64 output function (Steele, Lea & Flood 2014, Stafford's "Mix13"
/// constants): a bijection of 64 bits whose outputs for consecutive inputs look independent.
IBVS_INLINE std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// xoshiro128++ on W lanes.
template <int W>
struct Xoshiro {
  typename NL<W>::U s0, s1, s2, s3;
  /// One 32-bit word per lane: the output rotl(s0 + s3, 7) + s0, then the step.
  IBVS_INLINE typename NL<W>::U next() {
    const typename NL<W>::U out = rotl(s0 + s3, 7) + s0, t = s1 << 9;
    s2 ^= s0;
    s3 ^= s1;
    s1 ^= s2;
    s0 ^= s3;
    s2 ^= t;
    s3 = rotl(s3, 11);
    return out;
  }
};

/// The 128-bit states of the 16 lanes, lane l: mix64(key0 + (2 l + 1) gamma) and
/// mix64(key1 + (2 l + 2) gamma), gamma = 2^64 / golden ratio (odd), so distinct lanes
/// get distinct inputs. An all-zero state would stay zero: it is nudged (one key pair
/// in 2^128 per lane). Word i of lane l in w[i][l].
IBVS_INLINE void seed_words(std::uint64_t key0, std::uint64_t key1, std::uint32_t (&w)[4][kLanes]) {
  constexpr std::uint64_t kGamma = 0x9e3779b97f4a7c15ULL;
  for (int l = 0; l < kLanes; ++l) {
    const std::uint64_t a = mix64(key0 + std::uint64_t(2 * l + 1) * kGamma);
    const std::uint64_t b = mix64(key1 + std::uint64_t(2 * l + 2) * kGamma);
    w[0][l] = std::uint32_t(a), w[1][l] = std::uint32_t(a >> 32);
    w[2][l] = std::uint32_t(b), w[3][l] = std::uint32_t(b >> 32);
    if ((a | b) == 0) w[0][l] = 1;
  }
}

constexpr std::uint32_t kFloatOne = 0x3f800000u;  // bits of 1.0f
constexpr std::uint32_t kFloatSign = 0x80000000u;

/// log(u) for u in (0, 1]: u = m 2^e with m in [sqrt(1/2), sqrt(2)), log m = 2 atanh(s),
/// s = (m - 1) / (m + 1), |s| <= 0.1716, by its series 2 s (1 + s^2/3 + ... + s^8/9)
/// (truncation 7e-10, below float's 6e-8); e log 2 in two parts (Cody & Waite), the first exact.
template <int W>
IBVS_INLINE typename NL<W>::F vlog(typename NL<W>::F u) {
  using F = typename NL<W>::F;
  using U = typename NL<W>::U;
  using I = typename NL<W>::I;
  const U ub = bitcast<U>(u);
  F m = bitcast<F>((ub & splat<U>(0x007fffffu)) | splat<U>(kFloatOne));
  F e = __builtin_convertvector(bitcast<I>(ub >> 23) - splat<I>(127), F);
  const U big = bitcast<U>(m > splat<F>(1.41421356f));
  m = fselect(big, splat<F>(0.5f) * m, m);
  e = fselect(big, e + splat<F>(1.0f), e);
  const F s = (m - splat<F>(1.0f)) / (m + splat<F>(1.0f));
  const F z = s * s;
  F p = splat<F>(1.0f / 9);
  p = p * z + splat<F>(1.0f / 7);
  p = p * z + splat<F>(1.0f / 5);
  p = p * z + splat<F>(1.0f / 3);
  p = p * z + splat<F>(1.0f);
  const F lm = (splat<F>(2.0f) * s) * p;
  return e * splat<F>(0.693359375f) + (e * splat<F>(-2.12194440e-4f) + lm);
}

/// sqrt(y) for y in [0, 45] by +, -, * only (GCC and Clang have no portable vector
/// sqrt): 1/sqrt(y) from the halved exponent bits (Lomont's constant, within 3.5 %),
/// three Newton steps x (3/2 - (y/2) x^2) (error 3.5e-2 -> 1.8e-3 -> 5e-6 -> 4e-11,
/// below rounding), times y. y = 0 (u = 1) is set aside: its start 1.3e19 would
/// overflow x^2 and give 0 inf = NaN; it gives 0.
template <int W>
IBVS_INLINE typename NL<W>::F vsqrt(typename NL<W>::F y) {
  using F = typename NL<W>::F;
  using U = typename NL<W>::U;
  const U pos = bitcast<U>(y > splat<F>(0.0f));
  const F yc = fselect(pos, y, splat<F>(1.0f));
  F x = bitcast<F>(splat<U>(0x5f375a86u) - (bitcast<U>(yc) >> 1));
  const F h = splat<F>(0.5f) * yc;
  for (int i = 0; i < 3; ++i) x = x * (splat<F>(1.5f) - h * (x * x));
  return fselect(pos, yc * x, splat<F>(0.0f));
}

/// n! as a float (exact up to 13!).
constexpr float ffact(int n) { return n <= 1 ? 1.0f : float(n) * ffact(n - 1); }

/// sin t and cos t for t in [0, pi/4] by their Taylor series to t^9 / t^10
/// (truncation 2e-9 / 1e-10), Horner in t^2.
template <class F>
IBVS_INLINE void vsincos(F t, F& s, F& c) {
  const F t2 = t * t;
  F p = splat<F>(1.0f / ffact(9));
  p = p * t2 + splat<F>(-1.0f / ffact(7));
  p = p * t2 + splat<F>(1.0f / ffact(5));
  p = p * t2 + splat<F>(-1.0f / ffact(3));
  p = p * t2 + splat<F>(1.0f);
  s = t * p;
  F q = splat<F>(-1.0f / ffact(10));
  q = q * t2 + splat<F>(1.0f / ffact(8));
  q = q * t2 + splat<F>(-1.0f / ffact(6));
  q = q * t2 + splat<F>(1.0f / ffact(4));
  q = q * t2 + splat<F>(-1.0f / ffact(2));
  c = q * t2 + splat<F>(1.0f);
}

/// Box-Muller (1958) on W lanes from two words a, b per lane: the radius sqrt(-2 log u),
/// u = (a >> 1) 2^-31 + 2^-32 in (0, 1] (|x| <= 6.7); the angle t = (pi/4) f, f in [0, 1)
/// from bits 6..28 of b, then (cos t, sin t) swapped by bit 31 (the reflection in the
/// diagonal) and each sign set by bits 30 and 29 (the reflections in the axes): a
/// uniform angle on the whole circle.
template <int W>
IBVS_INLINE void box_muller(typename NL<W>::U a, typename NL<W>::U b, typename NL<W>::F& x,
                            typename NL<W>::F& y) {
  using F = typename NL<W>::F;
  using U = typename NL<W>::U;
  using I = typename NL<W>::I;
  const F u = __builtin_convertvector(bitcast<I>(a >> 1), F) * splat<F>(0x1p-31f) + splat<F>(0x1p-32f);
  const F r = vsqrt<W>(splat<F>(-2.0f) * vlog<W>(u));  // -2 log u >= 0
  const F f = bitcast<F>(((b << 3) >> 9) | splat<U>(kFloatOne)) - splat<F>(1.0f);
  F s, c;
  vsincos(splat<F>(0.785398163f) * f, s, c);
  const U swap = splat<U>(0u) - (b >> 31);
  const U xb = bitcast<U>(fselect(swap, s, c)) ^ ((b << 1) & splat<U>(kFloatSign));
  const U yb = bitcast<U>(fselect(swap, c, s)) ^ ((b << 2) & splat<U>(kFloatSign));
  x = r * bitcast<F>(xb);
  y = r * bitcast<F>(yb);
}

/// W floats to doubles (exact), in two halves of the path's double width.
template <int W>
IBVS_INLINE void widen(typename NL<W>::F v, double* out) {
  typename NL<W>::H h[2];
  std::memcpy(h, &v, sizeof v);
  using D = typename NL<W>::D;
  const D lo = __builtin_convertvector(h[0], D), hi = __builtin_convertvector(h[1], D);
  std::memcpy(out, &lo, sizeof lo);
  std::memcpy(out + W / 2, &hi, sizeof hi);
}

/// out[0..n): blocks of 32, out[32 k + l] and out[32 k + 16 + l] lane l's pair k; a
/// last partial block is computed whole and cut, so a fill is a prefix of a longer one.
/// The 16 lanes run as 16 / W chunks of W, each its own chain; W = 16 does two blocks
/// per turn for the same reason.
template <int W>
IBVS_INLINE void normals_body(std::uint64_t key0, std::uint64_t key1, double* out, long n) {
  constexpr int C = kLanes / W;
  std::uint32_t w[4][kLanes];
  seed_words(key0, key1, w);
  Xoshiro<W> g[C];
  for (int c = 0; c < C; ++c) {
    std::memcpy(&g[c].s0, w[0] + c * W, sizeof g[c].s0);
    std::memcpy(&g[c].s1, w[1] + c * W, sizeof g[c].s1);
    std::memcpy(&g[c].s2, w[2] + c * W, sizeof g[c].s2);
    std::memcpy(&g[c].s3, w[3] + c * W, sizeof g[c].s3);
  }
  using F = typename NL<W>::F;
  const auto block = [&](double* o) IBVS_LAMBDA_INLINE {
    // One chunk after another: interleaved, 4 chunks overflow SSE2's 16 registers
    // (and 2 on AVX2 measured no faster).
#pragma GCC unroll 1
    for (int c = 0; c < C; ++c) {
      const auto a = g[c].next(), b = g[c].next();
      F x, y;
      box_muller<W>(a, b, x, y);
      widen<W>(x, o + c * W);
      widen<W>(y, o + kLanes + c * W);
    }
  };
  long j = 0;
  if constexpr (W == 16) {
    for (; j + 4 * kLanes <= n; j += 4 * kLanes) {
      const auto a0 = g[0].next(), b0 = g[0].next(), a1 = g[0].next(), b1 = g[0].next();
      F x0, y0, x1, y1;
      box_muller<W>(a0, b0, x0, y0);
      box_muller<W>(a1, b1, x1, y1);
      widen<W>(x0, out + j);
      widen<W>(y0, out + j + kLanes);
      widen<W>(x1, out + j + 2 * kLanes);
      widen<W>(y1, out + j + 3 * kLanes);
    }
  }
  for (; j + 2 * kLanes <= n; j += 2 * kLanes) block(out + j);
  if (j < n) {
    double t[2 * kLanes];
    block(t);
    std::memcpy(out + j, t, std::size_t(n - j) * sizeof(double));
  }
}
