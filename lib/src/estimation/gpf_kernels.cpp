// The gpf's particle kernels (gpf_kernels.hpp), one body compiled three times:
// plain x86-64 (SSE2), AVX2 and AVX-512F, via GCC/Clang's target attribute on
// thin wrappers around always-inlined bodies. This unit is compiled with
// -ffp-contract=off (lib/CMakeLists.txt) and without -ffast-math, so the
// compiler may only vectorize what keeps every IEEE operation as written:
// each path computes the same operations in the same order, only several
// elements at a time. Sums use four interleaved partial sums (fixed lane count
// on every path), exp uses only +, -, *, / and bit moves.
#include "gpf_kernels.hpp"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <type_traits>

namespace ibvs::gpf_kernels {
namespace {

#define IBVS_INLINE [[gnu::always_inline]] inline
#define IBVS_LAMBDA_INLINE __attribute__((always_inline))

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

IBVS_INLINE std::uint64_t bits(double x) {
  std::uint64_t u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}
IBVS_INLINE double from_bits(std::uint64_t u) {
  double x;
  std::memcpy(&x, &u, sizeof x);
  return x;
}

/// floor(v) for |v| < 2^51: round to nearest by the 1.5 2^52 shift, then step down if above.
IBVS_INLINE double floor_small(double v) {
  const double r = (v + 0x1.8p52) - 0x1.8p52;
  return r > v ? r - 1.0 : r;
}

/// 2^b for an integer-valued b in [-1022, 1023]: its biased exponent b + 1023 read
/// off the mantissa of (b + 1023) + 2^52 and moved into the exponent field.
IBVS_INLINE double pow2i(double b) {
  const std::uint64_t e = bits((b + 1023.0) + 0x1p52) - bits(0x1p52);
  return from_bits(e << 52);
}

/// exp(x) by the Cephes rational approximation (Moshier), operation for operation
/// as Eigen 3.4's packet exp for doubles without FMA (pexp_double with SSE2): so the
/// weights keep the bits of the former Eigen-expression code. x is clamped to
/// +-709.784 (so exp(-inf) is the tiny positive exp(-709.784), as Eigen's), and
/// 2^n is applied in four factors 2^b 2^b 2^b 2^(n - 3b), b = floor(n / 4).
IBVS_INLINE double exp_body(double x0) {
  double x = x0 < 709.784 ? x0 : 709.784;
  x = x > -709.784 ? x : -709.784;
  double fx = 1.4426950408889634073599 * x;
  fx = fx + 0.5;
  fx = floor_small(fx);
  const double t = fx * 0.693145751953125;
  const double z = fx * 1.42860682030941723212e-6;
  x = x - t;
  x = x - z;
  const double x2 = x * x;
  double px = 1.26177193074810590878e-4 * x2;
  px = px + 3.02994407707441961300e-2;
  px = px * x2;
  px = px + 9.99999999999999999910e-1;
  px = px * x;
  double qx = 3.00198505138664455042e-6 * x2;
  qx = qx + 2.52448340349684104192e-3;
  qx = qx * x2;
  qx = qx + 2.27265548208155028766e-1;
  qx = qx * x2;
  qx = qx + 2.00000000000000000009e0;
  x = px / (qx - px);
  x = 2.0 * x;
  x = x + 1.0;
  const double b = floor_small(fx * 0.25);
  const double c = pow2i(b);
  double out = x * c;
  out = out * c;
  out = out * c;
  out = out * pow2i(((fx - b) - b) - b);
  return out > x0 ? out : x0;
}

/// Two doubles as one value (GCC/Clang vector extension): elementwise IEEE
/// operations, two lanes at a time on every target. U2 is the same 128 bits as
/// two unsigned 64-bit integers (comparison masks, exponent bits).
typedef double V2 __attribute__((vector_size(16)));
typedef unsigned long long U2 __attribute__((vector_size(16)));

IBVS_INLINE V2 load2(const double* p) {
  V2 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
IBVS_INLINE void store2(double* p, V2 v) { std::memcpy(p, &v, sizeof v); }
template <class To, class From>
IBVS_INLINE To bitcast(From f) {
  static_assert(sizeof(To) == sizeof(From));
  To t;
  std::memcpy(&t, &f, sizeof t);
  return t;
}
template <class Mask>
IBVS_INLINE U2 mask2(Mask m) { return bitcast<U2>(m); }
IBVS_INLINE V2 splat2(double x) { return V2{x, x}; }
/// m ? a : b lane by lane, m a comparison mask (all ones or all zeros per lane).
IBVS_INLINE V2 select2(U2 m, V2 a, V2 b) { return bitcast<V2>((m & bitcast<U2>(a)) | (~m & bitcast<U2>(b))); }

/// Four doubles (the AVX2 path's exp; only ever inlined into code compiled for
/// AVX2, so the ABI change -Wpsabi warns about never applies: -Wno-psabi).
typedef double V4 __attribute__((vector_size(32)));
typedef unsigned long long U4 __attribute__((vector_size(32)));
/// Eight doubles: the AVX-512 path's exp.
typedef double V8 __attribute__((vector_size(64)));
typedef unsigned long long U8 __attribute__((vector_size(64)));
template <class V>
struct Lanes;
template <>
struct Lanes<V2> {
  using U = U2;
  [[gnu::always_inline]] static V2 splat(double x) { return V2{x, x}; }
};
template <>
struct Lanes<V4> {
  using U = U4;
  [[gnu::always_inline]] static V4 splat(double x) { return V4{x, x, x, x}; }
};
template <>
struct Lanes<V8> {
  using U = U8;
  [[gnu::always_inline]] static V8 splat(double x) { return V8{x, x, x, x, x, x, x, x}; }
};
template <class V>
IBVS_INLINE V vsplat(double x) { return Lanes<V>::splat(x); }
template <class V>
IBVS_INLINE V vload(const double* p) {
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <class V>
IBVS_INLINE void vstore(double* p, V v) { std::memcpy(p, &v, sizeof v); }
template <class V, class Mask>
IBVS_INLINE typename Lanes<V>::U vmask(Mask m) { return bitcast<typename Lanes<V>::U>(m); }
template <class V, class U>
IBVS_INLINE V vselect(U m, V a, V b) { return bitcast<V>((m & bitcast<U>(a)) | (~m & bitcast<U>(b))); }
template <class V>
IBVS_INLINE V vfloor_small(V v) {
  const V r = (v + vsplat<V>(0x1.8p52)) - vsplat<V>(0x1.8p52);
  return r > v ? r - vsplat<V>(1.0) : r;
}
template <class V>
IBVS_INLINE V vpow2i(V b) {
  using U = typename Lanes<V>::U;
  const U e = bitcast<U>((b + vsplat<V>(1023.0)) + vsplat<V>(0x1p52)) - bitcast<U>(vsplat<V>(0x1p52));
  return bitcast<V>(e << 52);
}

/// exp_body on the lanes of V (V2, V4, V8): the same operations, in the same order, on each.
template <class V>
IBVS_INLINE V vexp(V x0) {
  V x = x0 < vsplat<V>(709.784) ? x0 : vsplat<V>(709.784);
  x = x > vsplat<V>(-709.784) ? x : vsplat<V>(-709.784);
  V fx = vsplat<V>(1.4426950408889634073599) * x;
  fx = fx + vsplat<V>(0.5);
  fx = vfloor_small(fx);
  const V t = fx * vsplat<V>(0.693145751953125);
  const V z = fx * vsplat<V>(1.42860682030941723212e-6);
  x = x - t;
  x = x - z;
  const V x2 = x * x;
  V px = vsplat<V>(1.26177193074810590878e-4) * x2;
  px = px + vsplat<V>(3.02994407707441961300e-2);
  px = px * x2;
  px = px + vsplat<V>(9.99999999999999999910e-1);
  px = px * x;
  V qx = vsplat<V>(3.00198505138664455042e-6) * x2;
  qx = qx + vsplat<V>(2.52448340349684104192e-3);
  qx = qx * x2;
  qx = qx + vsplat<V>(2.27265548208155028766e-1);
  qx = qx * x2;
  qx = qx + vsplat<V>(2.00000000000000000009e0);
  x = px / (qx - px);
  x = vsplat<V>(2.0) * x;
  x = x + vsplat<V>(1.0);
  const V b = vfloor_small(fx * vsplat<V>(0.25));
  const V c = vpow2i(b);
  V out = x * c;
  out = out * c;
  out = out * c;
  out = out * vpow2i(((fx - b) - b) - b);
  return out > x0 ? out : x0;
}

/// The weight of sample j: w = exp(a (lw - mx)). A last odd element is Eigen's
/// scalar tail, std::exp (the only libm call; identical on every path of one machine).
IBVS_INLINE double weight(const double* lw, long j, double mx, double a) { return exp_body(a * (lw[j] - mx)); }
IBVS_INLINE double weight_tail(const double* lw, long j, double mx, double a) { return std::exp(a * (lw[j] - mx)); }

// The order of every sum of M terms t_j (Eigen 3.4's packet reduction with 2-wide
// packets, two of them): four partial sums p_k = t_k + t_{k+4} + ..., over the first
// 4 floor(M / 4) terms, combined as (p0 + p2 [+ t_{4q}]) + (p1 + p3 [+ t_{4q+1}]),
// then + t_{M-1} when M is odd; M = 2, 3: t0 + t1 [+ t2]; M = 1: t0.

constexpr int kW = 0, kW2 = 1, k0 = 2, k1 = 3, k2 = 4, k00 = 5, k11 = 6, k22 = 7, k01 = 8, k02 = 9, k12 = 10;
constexpr int kTerms = 11;

// One element (T = double) or two lanes (T = V2): the same expressions, so the same bits.
template <class T>
IBVS_INLINE void moment_terms(T w, T d0, T d1, T d2, T* t) {
  t[kW] = w;
  t[kW2] = w * w;
  t[k0] = w * d0;
  t[k1] = w * d1;
  t[k2] = w * d2;
  t[k00] = w * (d0 * d0);
  t[k11] = w * (d1 * d1);
  t[k22] = w * (d2 * d2);
  t[k01] = (w * d0) * d1;
  t[k02] = (w * d0) * d2;
  t[k12] = (w * d1) * d2;
}

template <int K>
IBVS_INLINE void add(double* r, const double* t) {
  for (int i = 0; i < K; ++i) r[i] += t[i];
}

// Terms of element j: the weight (written to w[j]) and, for the moments, the rest.
template <bool kAll>
IBVS_INLINE void terms(const double* lw, const double* d0, const double* d1, const double* d2, long j, double mx,
                       double a, bool tail, double* w, double* t) {
  const double wj = tail ? weight_tail(lw, j, mx, a) : weight(lw, j, mx, a);
  w[j] = wj;
  if constexpr (kAll) {
    moment_terms(wj, d0[j], d1[j], d2[j], t);
  } else {
    t[kW] = wj;
    t[kW2] = wj * wj;
  }
}


/// The terms of elements j and j + 1 (lane 0 and 1), as moment_terms computes them.
template <bool kAll>
IBVS_INLINE void pair_terms(const double* w, const double* d0, const double* d1, const double* d2, long j, V2* t) {
  const V2 wv = load2(w + j);
  if constexpr (kAll) {
    moment_terms(wv, load2(d0 + j), load2(d1 + j), load2(d2 + j), t);
  } else {
    t[kW] = wv;
    t[kW2] = wv * wv;
  }
}

/// weights_sums for M >= 4 on AVX2 (E = 4) and AVX-512 (E = 8): the weights first, E at a
/// time by vexp (on AVX-512 two per turn, independent chains), then
/// their terms four at a time into one 4-lane accumulator per sum, whose lanes are the
/// partial sums p0 .. p3 of the order above (element j into lane j mod 4): the generic
/// path's bits, with wider additions.
template <bool kAll, int E>
IBVS_INLINE void weights_sums_wide(const double* lw, const double* d0, const double* d1, const double* d2, long M,
                                   double mx, double a, double* w, double* res) {
  constexpr int K = kAll ? kTerms : 2;
  const long n4 = M / 4 * 4, n2 = M / 2 * 2;
  if constexpr (E == 8) {
    long j = 0;
    for (; j + 16 <= n2; j += 16) {
      // a and mx as scalar operands (broadcast by the operation: an embedded
      // broadcast on AVX-512); splat vectors here would be rebuilt lane by lane
      // every turn under the register pressure of exp's constants.
      const V8 x0 = a * (vload<V8>(lw + j) - mx);
      const V8 x1 = a * (vload<V8>(lw + j + 8) - mx);
      vstore(w + j, vexp(x0));
      vstore(w + j + 8, vexp(x1));
    }
    for (; j < n2; ++j) w[j] = weight(lw, j, mx, a);
  } else {
    long j = 0;
    for (; j + 4 <= n2; j += 4) vstore(w + j, vexp(a * (vload<V4>(lw + j) - mx)));
    for (; j < n2; j += 2) store2(w + j, vexp(a * (load2(lw + j) - mx)));
  }
  V4 acc[K], T[K];
  const auto quad = [&](long j, V4* t) IBVS_LAMBDA_INLINE {
    const V4 wv = vload<V4>(w + j);
    if constexpr (kAll) {
      moment_terms(wv, vload<V4>(d0 + j), vload<V4>(d1 + j), vload<V4>(d2 + j), t);
    } else {
      t[kW] = wv;
      t[kW2] = wv * wv;
    }
  };
  quad(0, acc);
  for (long j = 4; j < n4; j += 4) {
    quad(j, T);
    for (int i = 0; i < K; ++i) acc[i] += T[i];
  }
  double A0[K], A1[K];
  for (int i = 0; i < K; ++i) {
    double l[4];
    std::memcpy(l, &acc[i], sizeof l);
    A0[i] = l[0] + l[2];
    A1[i] = l[1] + l[3];
  }
  if (n2 > n4) {
    V2 P[K];
    pair_terms<kAll>(w, d0, d1, d2, n4, P);
    for (int i = 0; i < K; ++i) {
      double l[2];
      std::memcpy(l, &P[i], sizeof l);
      A0[i] += l[0];
      A1[i] += l[1];
    }
  }
  for (int i = 0; i < K; ++i) res[i] = A0[i] + A1[i];
  if (M > n2) {
    double u[K];
    terms<kAll>(lw, d0, d1, d2, M - 1, mx, a, true, w, u);
    add<K>(res, u);
  }
}

template <bool kAll, int kExpW>
IBVS_INLINE void weights_sums(const double* lw, const double* d0, const double* d1, const double* d2, long M,
                              double mx, double a, double* w, double* res) {
  constexpr int K = kAll ? kTerms : 2;
  if constexpr (kExpW >= 4) {
    if (M >= 4) return weights_sums_wide<kAll, kExpW>(lw, d0, d1, d2, M, mx, a, w, res);
  }
  const long n4 = M / 4 * 4, n2 = M / 2 * 2;
  double t[K], u[K];
  if (n2 == 0) {
    terms<kAll>(lw, d0, d1, d2, 0, mx, a, true, w, res);
    return;
  }
  if (n2 == 2) {
    terms<kAll>(lw, d0, d1, d2, 0, mx, a, false, w, res);
    terms<kAll>(lw, d0, d1, d2, 1, mx, a, false, w, t);
    add<K>(res, t);
  } else {
    // Weights first, two lanes at a time by vexp<V2>, then the sums (the generic
    // path; the wide paths reach here only for M < 4).
    for (long j = 0; j < n2; j += 2) store2(w + j, vexp(a * (load2(lw + j) - mx)));
    // Eigen's two packets as two 2-lane accumulators per sum: A holds (p0, p1),
    // B (p2, p3). Lane-wise these are the same operations as four scalar partial
    // sums, but the generic (SSE2) build runs them two at a time.
    V2 A[K], B[K], T[K];
    pair_terms<kAll>(w, d0, d1, d2, 0, A);
    pair_terms<kAll>(w, d0, d1, d2, 2, B);
    for (long j = 4; j < n4; j += 4) {
      pair_terms<kAll>(w, d0, d1, d2, j, T);
      for (int i = 0; i < K; ++i) A[i] += T[i];
      pair_terms<kAll>(w, d0, d1, d2, j + 2, T);
      for (int i = 0; i < K; ++i) B[i] += T[i];
    }
    for (int i = 0; i < K; ++i) A[i] += B[i];
    if (n2 > n4) {
      pair_terms<kAll>(w, d0, d1, d2, n4, T);
      for (int i = 0; i < K; ++i) A[i] += T[i];
    }
    for (int i = 0; i < K; ++i) {
      double l[2];
      std::memcpy(l, &A[i], sizeof l);
      res[i] = l[0] + l[1];
    }
  }
  if (M > n2) {
    terms<kAll>(lw, d0, d1, d2, M - 1, mx, a, true, w, u);
    add<K>(res, u);
  }
}

/// Max of lw with its first index (the same answer as one scan with a strict >):
/// W lanes (the path's register width: 2, 4 or 8 doubles), each keeping its
/// first maximum (a lane-wise select, which vectorizes), combined with ties to
/// the lowest index, then the elements past the last full W. The answer does not
/// depend on W. (Eight lanes on SSE2 and AVX2 had GCC compare element by element.)
template <int W>
IBVS_INLINE double argmax(const double* lw, long M, long* best) {
  using V = std::conditional_t<W == 2, V2, std::conditional_t<W == 4, V4, V8>>;
  using U = typename Lanes<V>::U;
  long b = 0, j0 = 1;
  double m = lw[0];
  if (M >= 2 * W) {
    V mv = vload<V>(lw);
    U iv;
    for (int k = 0; k < W; ++k) iv[k] = static_cast<unsigned long long>(k);
    U jv = iv;
    const long nw = M / W * W;
    for (long j = W; j < nw; j += W) {
      jv += W;
      const V x = vload<V>(lw + j);
      const U gt = vmask<V>(x > mv);
      mv = vselect(gt, x, mv);
      iv = (gt & jv) | (~gt & iv);
    }
    double ml[W];
    unsigned long long il[W];
    std::memcpy(ml, &mv, sizeof ml);
    std::memcpy(il, &iv, sizeof il);
    m = ml[0], b = long(il[0]);
    for (int k = 1; k < W; ++k)
      if (ml[k] > m || (ml[k] == m && long(il[k]) < b)) m = ml[k], b = long(il[k]);
    j0 = nw;
  }
  for (long j = j0; j < M; ++j)
    if (lw[j] > m) m = lw[j], b = j;
  *best = b;
  return lw[b];
}

/// The loop of both: the inputs copied to locals and the buffers declared
/// disjoint (__restrict), so the compiler may vectorize it (it did not when
/// every store to a buffer might have changed q). GCC vectorizes it by itself
/// for AVX2 and AVX-512 (an explicit 4-lane version measured slower on AVX2:
/// 1.39 against 0.85 ns per particle); kV2, the generic build, runs two lanes
/// at a time first.
template <bool kCart, bool kV2>
IBVS_INLINE void sample_loop(const Sample& q, const double* __restrict n0, const double* __restrict n1,
                             const double* __restrict n2, long M, double* __restrict d0, double* __restrict d1,
                             double* __restrict d2, double* __restrict lw) {
  const double l00 = q.l00, l10 = q.l10, l11 = q.l11, l20 = q.l20, l21 = q.l21, l22 = q.l22;
  const double m0 = q.m0, m1 = q.m1, m2 = q.m2, sx = q.sx, sy = q.sy, kx = q.kx, ky = q.ky;
  const double ex = m0 - sx, ey = m1 - sy, lim = kCart ? q.min_depth - m2 : -m2;
  long j0 = 0;
  if constexpr (kV2) {
    // The generic build: two lanes at a time, each lane the scalar loop's operations
    // (GCC's cost model keeps that loop scalar for SSE2).
    for (; j0 + 2 <= M; j0 += 2) {
      const V2 u0 = load2(n0 + j0), u1 = load2(n1 + j0), u2 = load2(n2 + j0);
      const V2 a = splat2(l00) * u0;
      const V2 b = splat2(l10) * u0 + splat2(l11) * u1;
      const V2 c = (splat2(l20) * u0 + splat2(l21) * u1) + splat2(l22) * u2;
      store2(d0 + j0, a), store2(d1 + j0, b), store2(d2 + j0, c);
      V2 rx, ry;
      if constexpr (kCart) {
        const V2 iz = splat2(1.0) / (splat2(m2) + c);
        rx = ((splat2(m0) + a) * iz - splat2(sx)) * splat2(kx), ry = ((splat2(m1) + b) * iz - splat2(sy)) * splat2(ky);
      } else {
        rx = (a + splat2(ex)) * splat2(kx), ry = (b + splat2(ey)) * splat2(ky);
      }
      const V2 v = splat2(-0.5) * (rx * rx) - splat2(0.5) * (ry * ry);
      store2(lw + j0, select2(mask2(c > splat2(lim)), v, splat2(kNegInf)));
    }
  }
  for (long j = j0; j < M; ++j) {
    const double a = l00 * n0[j];
    const double b = l10 * n0[j] + l11 * n1[j];
    const double c = (l20 * n0[j] + l21 * n1[j]) + l22 * n2[j];
    d0[j] = a, d1[j] = b, d2[j] = c;
    double rx, ry;
    if constexpr (kCart) {
      const double iz = 1.0 / (m2 + c);
      rx = ((m0 + a) * iz - sx) * kx, ry = ((m1 + b) * iz - sy) * ky;
    } else {
      rx = (a + ex) * kx, ry = (b + ey) * ky;
    }
    const double v = -0.5 * (rx * rx) - 0.5 * (ry * ry);
    // c > lim ? v : -inf as a bit select: with a ternary GCC computes v only on
    // one branch (v might trap) and leaves the loop scalar.
    const std::uint64_t keep = std::uint64_t(0) - std::uint64_t(c > lim);
    lw[j] = from_bits((bits(v) & keep) | (bits(kNegInf) & ~keep));
  }
}

/// The nine sums of the normals a, b, c (three blocks of M) that gpf.cpp's
/// moment matching needs (Table::normal_sums), each in the order of every sum here
/// (four partial sums, element j into p_{j mod 4}): kW = 2 keeps them as two
/// 2-lane accumulators (p0, p1), (p2, p3), kW = 4 as one 4-lane accumulator.
template <class T>
IBVS_INLINE void normal_terms(T x, T y, T z, T* t) {
  t[0] = x, t[1] = y, t[2] = z;
  t[3] = x * x, t[4] = y * y, t[5] = z * z;
  t[6] = x * y, t[7] = x * z, t[8] = y * z;
}

template <int kW>
IBVS_INLINE void normal_sums_body(const double* n, long M, double* out) {
  constexpr int K = 9;
  const double *a = n, *b = n + M, *c = n + 2 * M;
  const long n4 = M / 4 * 4;
  double A0[K] = {}, A1[K] = {};  // (p0 + p2) and (p1 + p3)
  if (n4 > 0) {
    if constexpr (kW == 4) {
      V4 acc[K], T[K];
      normal_terms(vload<V4>(a), vload<V4>(b), vload<V4>(c), acc);
      for (long j = 4; j < n4; j += 4) {
        normal_terms(vload<V4>(a + j), vload<V4>(b + j), vload<V4>(c + j), T);
        for (int i = 0; i < K; ++i) acc[i] += T[i];
      }
      for (int i = 0; i < K; ++i) {
        double l[4];
        std::memcpy(l, &acc[i], sizeof l);
        A0[i] = l[0] + l[2];
        A1[i] = l[1] + l[3];
      }
    } else {
      V2 P[K], Q[K], T[K];
      normal_terms(load2(a), load2(b), load2(c), P);
      normal_terms(load2(a + 2), load2(b + 2), load2(c + 2), Q);
      for (long j = 4; j < n4; j += 4) {
        normal_terms(load2(a + j), load2(b + j), load2(c + j), T);
        for (int i = 0; i < K; ++i) P[i] += T[i];
        normal_terms(load2(a + j + 2), load2(b + j + 2), load2(c + j + 2), T);
        for (int i = 0; i < K; ++i) Q[i] += T[i];
      }
      for (int i = 0; i < K; ++i) {
        P[i] += Q[i];
        double l[2];
        std::memcpy(l, &P[i], sizeof l);
        A0[i] = l[0];
        A1[i] = l[1];
      }
    }
  }
  for (long j = n4; j < M; ++j) {  // the last M mod 4 elements: lanes 0, 1, 2
    double t[K];
    normal_terms(a[j], b[j], c[j], t);
    double* dst = (j - n4) % 2 == 0 ? A0 : A1;
    for (int i = 0; i < K; ++i) dst[i] += t[i];
  }
  for (int i = 0; i < K; ++i) out[i] = A0[i] + A1[i];
}

// The particles' normals: the stream of lib/src/random/lane_normals.inl, compiled here per path.
#include "../random/lane_normals.inl"

/// d = L n, then the Gaussian log-likelihood in pixels, for the inverse-depth state
/// (x, y, rho): the feature is the state itself. Behind the camera: rho <= 0.
template <bool kV2, int kArgW>
IBVS_INLINE double sample_inverse_depth_body(const Sample& q, const double* n, long M, double* d0, double* d1,
                                             double* d2, double* lw, long* best) {
  sample_loop<false, kV2>(q, n, n + M, n + 2 * M, M, d0, d1, d2, lw);
  return argmax<kArgW>(lw, M, best);
}

/// The same for the cartesian state (X, Y, Z): the feature is (X / Z, Y / Z).
template <bool kV2, int kArgW>
IBVS_INLINE double sample_cartesian_body(const Sample& q, const double* n, long M, double* d0, double* d1,
                                         double* d2, double* lw, long* best) {
  sample_loop<true, kV2>(q, n, n + M, n + 2 * M, M, d0, d1, d2, lw);
  return argmax<kArgW>(lw, M, best);
}

// One set of wrappers per instruction set; the attribute makes the inlined bodies
// compile for it.
#define IBVS_KERNELS(SUFFIX, ATTR, V2LOOPS, EXPW, NW)                                                                           \
  ATTR double sample_inverse_depth_##SUFFIX(const Sample& q, const double* n, long M, double* d0, double* d1, \
                                            double* d2, double* lw, long* best) {                            \
    return sample_inverse_depth_body<V2LOOPS, EXPW>(q, n, M, d0, d1, d2, lw, best);                                         \
  }                                                                                                          \
  ATTR double sample_cartesian_##SUFFIX(const Sample& q, const double* n, long M, double* d0, double* d1,     \
                                        double* d2, double* lw, long* best) {                                \
    return sample_cartesian_body<V2LOOPS, EXPW>(q, n, M, d0, d1, d2, lw, best);                                             \
  }                                                                                                          \
  ATTR void weights_##SUFFIX(const double* lw, long M, double mx, double a, double* w, double* W, double* W2) { \
    double r[2];                                                                                             \
    weights_sums<false, EXPW>(lw, nullptr, nullptr, nullptr, M, mx, a, w, r);                                     \
    *W = r[kW], *W2 = r[kW2];                                                                                \
  }                                                                                                          \
  ATTR void weights_moments_##SUFFIX(const double* lw, const double* d0, const double* d1, const double* d2,  \
                                     long M, double mx, double a, double* w, Moments* out) {                 \
    double r[kTerms];                                                                                        \
    weights_sums<true, EXPW>(lw, d0, d1, d2, M, mx, a, w, r);                                                     \
    *out = Moments{r[kW], r[kW2], r[k0], r[k1], r[k2], r[k00], r[k11], r[k22], r[k01], r[k02], r[k12]};      \
  }                                                                                                          \
  ATTR void normals_##SUFFIX(std::uint64_t key0, std::uint64_t key1, double* out, long n) {                 \
    normals_body<NW>(key0, key1, out, n);                                                                    \
  }                                                                                                          \
  ATTR void normal_sums_##SUFFIX(const double* n, long M, double* out) {                                    \
    normal_sums_body<EXPW == 2 ? 2 : 4>(n, M, out);                                                          \
  }                                                                                                          \
  const Table table_##SUFFIX{sample_inverse_depth_##SUFFIX, sample_cartesian_##SUFFIX, weights_##SUFFIX,    \
                             weights_moments_##SUFFIX, normals_##SUFFIX, normal_sums_##SUFFIX};

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define IBVS_X86 1
IBVS_KERNELS(generic, , true, 2, 4)
IBVS_KERNELS(avx2, __attribute__((target("avx2"))), false, 4, 8)
IBVS_KERNELS(avx512, __attribute__((target("avx512f"))), false, 8, 16)
#else
IBVS_KERNELS(generic, , true, 2, 4)
#endif

}  // namespace

const Table& table(Isa isa) {
#ifdef IBVS_X86
  if (isa == Isa::avx512) return table_avx512;
  if (isa == Isa::avx2) return table_avx2;
#endif
  (void)isa;
  return table_generic;
}

const Table& dispatch() {
  static const Table& t = table(best());
  return t;
}

double exp_fixed(double x) { return exp_body(x); }

void box_muller_fixed(const std::uint32_t* a, const std::uint32_t* b, double* x, double* y) {
  for (int c = 0; c < kLanes; c += 4) {
    NL<4>::U av, bv;
    std::memcpy(&av, a + c, sizeof av);
    std::memcpy(&bv, b + c, sizeof bv);
    NL<4>::F xv, yv;
    box_muller<4>(av, bv, xv, yv);
    widen<4>(xv, x + c);
    widen<4>(yv, y + c);
  }
}

}  // namespace ibvs::gpf_kernels
