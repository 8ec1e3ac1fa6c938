#include "ibvs/control/pinv.hpp"

#include "ibvs/features/interaction.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace ibvs {

// The point path's helpers are inlined into each instruction set's wrapper
// (fast_points_* below), so that each compiles them for its own target.
#define IBVS_INLINE [[gnu::always_inline]] inline
#define IBVS_LAMBDA_INLINE __attribute__((always_inline))

Mat6X pinv(const MatX6& L, double threshold) {
  // Thin U/V need a dynamic column count in Eigen's JacobiSVD (it asserts otherwise).
  Eigen::JacobiSVD<MatX> svd(MatX(L), Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& sv = svd.singularValues();
  const double cut = threshold * (sv.size() ? sv[0] : 0.0);
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(sv.size());
  for (Eigen::Index i = 0; i < sv.size(); ++i)
    if (sv[i] > cut) inv[i] = 1.0 / sv[i];
  return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
}

PinvSolver::PinvSolver(Eigen::Index rows)
    : svd_(rows, 6, Eigen::ComputeThinU | Eigen::ComputeThinV), L_(rows, 6), L_points_(rows, 6), iz_(rows / 2) {}

namespace {

/// Inverse of a symmetric 3x3 matrix (upper triangle read) by cofactors, with
/// its leading principal minors m00, m00 m11 - m01^2 and det checked positive.
template <class M3>
IBVS_INLINE bool inverse_spd3(const M3& M, Mat3& Mi) {
  const double c00 = M(1, 1) * M(2, 2) - M(1, 2) * M(1, 2);
  const double c01 = M(0, 2) * M(1, 2) - M(0, 1) * M(2, 2);
  const double c02 = M(0, 1) * M(1, 2) - M(0, 2) * M(1, 1);
  const double c11 = M(0, 0) * M(2, 2) - M(0, 2) * M(0, 2);
  const double c12 = M(0, 1) * M(0, 2) - M(0, 0) * M(1, 2);
  const double c22 = M(0, 0) * M(1, 1) - M(0, 1) * M(0, 1);
  const double det = M(0, 0) * c00 + M(0, 1) * c01 + M(0, 2) * c02;
  if (!(M(0, 0) > 0 && c22 > 0 && det > 0)) return false;
  const double id = 1.0 / det;
  Mi(0, 0) = c00 * id, Mi(0, 1) = c01 * id, Mi(0, 2) = c02 * id;
  Mi(1, 0) = Mi(0, 1), Mi(1, 1) = c11 * id, Mi(1, 2) = c12 * id;
  Mi(2, 0) = Mi(0, 2), Mi(2, 1) = Mi(1, 2), Mi(2, 2) = c22 * id;
  return true;
}

/// Upper triangle of A = L^T L and g = L^T b, summed over the rows in order
/// (fixed-size inner work; Eigen's general product would treat the dynamic
/// inner size as a large GEMM). The lower triangle is left as it was.
void normal_equations(const MatX6& L, const VecX& b, Mat6& A, Vec6& g) {
  const Eigen::Index m = L.rows();
  const double* c = L.data();  // column-major: L(r, j) = c[j m + r]
  double a[6][6] = {}, h[6] = {};
  for (Eigen::Index r = 0; r < m; ++r) {
    double l[6];
    for (int j = 0; j < 6; ++j) l[j] = c[j * m + r];
    for (int i = 0; i < 6; ++i) {
      for (int j = i; j < 6; ++j) a[i][j] += l[i] * l[j];
      h[i] += b[r] * l[i];
    }
  }
  for (int i = 0; i < 6; ++i) {
    for (int j = i; j < 6; ++j) A(i, j) = a[i][j];
    g[i] = h[i];
  }
}

/// L^T (b - L x): the residual of the normal equations taken on L itself.
Vec6 residual_normal(const MatX6& L, const VecX& b, const Vec6& x) {
  const Eigen::Index m = L.rows();
  const double* c = L.data();
  double h[6] = {};
  for (Eigen::Index r = 0; r < m; ++r) {
    double l[6];
    for (int j = 0; j < 6; ++j) l[j] = c[j * m + r];
    double res = b[r];
    for (int j = 0; j < 6; ++j) res -= l[j] * x[j];
    for (int j = 0; j < 6; ++j) h[j] += res * l[j];
  }
  return Vec6(h[0], h[1], h[2], h[3], h[4], h[5]);
}

/// Cholesky A = C C^T of a 6x6 SPD matrix and the inverse of C, by plain loops
/// (Eigen's solve against the identity takes its blocked path: slower here).
/// Returns false when A is not numerically positive definite.
bool cholesky_inverse_factor(const Mat6& A, Mat6& Ci) {
  Mat6 C = Mat6::Zero();
  for (int j = 0; j < 6; ++j) {
    double d = A(j, j);
    for (int k = 0; k < j; ++k) d -= C(j, k) * C(j, k);
    if (!(d > 0)) return false;
    C(j, j) = std::sqrt(d);
    for (int i = j + 1; i < 6; ++i) {
      double s = A(i, j);
      for (int k = 0; k < j; ++k) s -= C(i, k) * C(j, k);
      C(i, j) = s / C(j, j);
    }
  }
  Ci.setZero();
  for (int j = 0; j < 6; ++j) {
    Ci(j, j) = 1.0 / C(j, j);
    for (int i = j + 1; i < 6; ++i) {
      double s = 0;
      for (int k = j; k < i; ++k) s += C(i, k) * Ci(k, j);
      Ci(i, j) = -s / C(i, i);
    }
  }
  return true;
}

/// The certificate: sigma_min^2 >= lo and sigma_max^2 <= hi with lo > threshold^2 hi.
bool certified(double lo, double hi) { return std::isfinite(lo) && lo > kPinvThreshold * kPinvThreshold * hi; }

}  // namespace

namespace {

/// inverse_spd6, also giving trace(P^-1) for the accuracy bound.
bool inverse_blocks(const Mat6& A, Mat6& Ai, double& trace_Pi) {
  Mat3 P, S, Pi, Ti;
  P = A.topLeftCorner<3, 3>();
  S = A.bottomRightCorner<3, 3>();
  const Mat3 Q = A.topRightCorner<3, 3>();
  if (!inverse_spd3(P, Pi)) return false;
  const Mat3 K = Pi * Q;
  // Upper triangle of T = S - Q^T K (symmetric: Q^T P^-1 Q).
  Mat3 T;
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) T(i, j) = S(i, j) - Q.col(i).dot(K.col(j));
  if (!inverse_spd3(T, Ti)) return false;
  const Mat3 KTi = K * Ti;
  Ai.topLeftCorner<3, 3>() = Pi + KTi * K.transpose();
  Ai.topRightCorner<3, 3>() = -KTi;
  Ai.bottomLeftCorner<3, 3>() = -KTi.transpose();
  Ai.bottomRightCorner<3, 3>() = Ti;
  trace_Pi = Pi.trace();
  return true;
}

// The block inverse's error, measured on random SPD matrices (docs/performance.md):
// ||Ai - A^-1||_F <= ~10 eps cond(A) cond(P) ||A^-1||_F, against ~eps cond(A) for
// Cholesky. trace(M) trace(M^-1) >= cond(M) for SPD M, so
// trace(A) trace(A^-1) trace(P) trace(P^-1) <= kBlockCondLimit keeps that
// error delta below ~2e-7, and one refinement step takes x's error from
// delta |x| to about delta^2 |x| (5e-14) plus the rounding floor the
// Cholesky path has too. The certificate's trace(A) trace(A^-1) < 1e12 is
// implied (trace(P) trace(P^-1) >= 9). The shipped scenes stay below 3e7.
constexpr double kBlockCondLimit = 1e8;
// A refinement step larger than this (max norms, relative to x) means the bound
// above did not hold: the general path is taken instead.
constexpr double kBlockStepLimit = 1e-6;

}  // namespace

bool inverse_spd6(const Mat6& A, Mat6& Ai) {
  double trace_Pi;
  return inverse_blocks(A, Ai, trace_Pi);
}

namespace {

/// A^-1 by the same 3x3 blocks, kept factored instead of formed:
/// A^-1 v = (P^-1 v1 - K y2, y2) with y2 = T^-1 (v2 - K^T v1).
struct Blocks {
  Mat3 Pi, K, Ti;
  double trace_Pi = 0, trace_Ai = 0;

  IBVS_INLINE bool factor(const Mat6& A) {
    const auto Q = A.topRightCorner<3, 3>();  // blocks read in place: no copies
    if (!inverse_spd3(A.topLeftCorner<3, 3>(), Pi)) return false;
    K.noalias() = Pi * Q;
    Mat3 T;  // upper triangle of S - Q^T K
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j) T(i, j) = A(3 + i, 3 + j) - Q.col(i).dot(K.col(j));
    if (!inverse_spd3(T, Ti)) return false;
    // trace(A^-1) = trace(P^-1 + K T^-1 K^T) + trace(T^-1), and trace(K T^-1 K^T) =
    // sum_ab T^-1_ab (K^T K)_ab (both symmetric: the diagonal once, the rest twice).
    trace_Pi = Pi(0, 0) + Pi(1, 1) + Pi(2, 2);
    const Vec3 k0 = K.col(0), k1 = K.col(1), k2 = K.col(2);
    const double q = Ti(0, 0) * k0.squaredNorm() + Ti(1, 1) * k1.squaredNorm() + Ti(2, 2) * k2.squaredNorm() +
                     2 * (Ti(0, 1) * k0.dot(k1) + Ti(0, 2) * k0.dot(k2) + Ti(1, 2) * k1.dot(k2));
    trace_Ai = trace_Pi + q + (Ti(0, 0) + Ti(1, 1) + Ti(2, 2));
    return true;
  }

  IBVS_INLINE Vec6 solve(const Vec6& v) const {
    const Vec3 v1 = v.head<3>();
    const Vec3 y2 = Ti * (v.tail<3>() - K.transpose() * v1);
    const Vec3 y1 = Pi * v1 - K * y2;
    Vec6 y;  // not the comma initializer: GCC called it out of line, for the default target
    y[0] = y1[0], y[1] = y1[1], y[2] = y1[2], y[3] = y2[0], y[4] = y2[1], y[5] = y2[2];
    return y;
  }
};

/// The fast path shared by solve() and solve_points(): x = A^-1 g by blocks, one
/// refinement step on r(x) = L^T (b - L x), under the bounds explained above.
template <class Residual>
IBVS_INLINE bool block_solve(const Mat6& A, const Vec6& g, const Residual& residual, Vec6& x) {
  Blocks f;
  const double trace_P = A(0, 0) + A(1, 1) + A(2, 2);
  if (!f.factor(A) || !(A.trace() * f.trace_Ai * trace_P * f.trace_Pi <= kBlockCondLimit)) return false;
  x = f.solve(g);
  const Vec6 dx = f.solve(residual(x));
  x += dx;
  return dx.cwiseAbs().maxCoeff() <= kBlockStepLimit * x.cwiseAbs().maxCoeff();
}

/// Two points at a time, one per lane (GCC/Clang vector types: SSE2 on the
/// generic target, and the same two-lane order on every target).
using V2 = double __attribute__((vector_size(16)));

/// The sums of A = L^T L (upper triangle) and g = L^T b for L =
/// stack_interaction(s, Z), from the closed forms of l_u l_u^T + l_v l_v^T per
/// point (l_u, l_v its two rows, a = 1/Z, rho = x^2 + y^2): A00 = A11 = a^2,
/// A01 = A25 = 0, A02 = -x a^2, A03 = -A14 = -a x y, A04 = a (1 + x^2),
/// A05 = -a y, A12 = -y a^2, A13 = -a (1 + y^2), A15 = a x, A22 = a^2 rho,
/// A23 = a y (1 + rho), A24 = -a x (1 + rho), A33 = (xy)^2 + (1 + y^2)^2,
/// A34 = -x y (2 + rho), A35 = -x, A44 = (1 + x^2)^2 + (xy)^2, A45 = -y,
/// A55 = rho: half the products of the row-by-row sums, the same matrix up to
/// rounding (tests/unit/test_pinv_fast.cpp). T is double or V2.
template <class T>
struct PointSums {
  T a00{}, a02{}, a03{}, a04{}, a05{}, a12{}, a13{}, a15{}, a22{}, a23{}, a24{}, a33{}, a34{}, a35{}, a44{}, a45{},
      a55{}, g0{}, g1{}, g2{}, g3{}, g4{}, g5{};

  IBVS_INLINE void add(T x, T y, T a, T eu, T ev) {
    const T xx = x * x, yy = y * y, xy = x * y, aa = a * a, ax = a * x, ay = a * y, rho = xx + yy;
    const T px = 1 + xx, py = 1 + yy;
    a00 += aa, a02 -= x * aa, a03 -= ax * y, a04 += a * px, a05 -= ay;
    a12 -= y * aa, a13 -= a * py, a15 += ax;
    a22 += aa * rho, a23 += ay * (1 + rho), a24 -= ax * (1 + rho);
    a33 += xy * xy + py * py, a34 -= xy * (2 + rho), a35 -= x;
    a44 += px * px + xy * xy, a45 -= y, a55 += rho;
    g0 -= a * eu, g1 -= a * ev, g2 += ax * eu + ay * ev;
    g3 += xy * eu + py * ev, g4 -= px * eu + xy * ev, g5 += y * eu - x * ev;
  }
};

/// L^T (b - L x) for L = stack_interaction(s, Z), its entries formed exactly as
/// interaction_matrix() forms them. T is double or V2.
template <class T>
struct PointResidual {
  T h0{}, h1{}, h2{}, h3{}, h4{}, h5{};

  IBVS_INLINE void add(T px, T py, T iz, T bu, T bv, const Vec6& x) {
    const T l2u = px * iz, l3u = px * py, l4u = -(1 + px * px);  // row u: -iz, 0, l2u, l3u, l4u, py
    const T l2v = py * iz, l3v = 1 + py * py, l4v = -px * py;    // row v: 0, -iz, l2v, l3v, l4v, -px
    const T ru = bu - (-iz * x[0] + l2u * x[2] + l3u * x[3] + l4u * x[4] + py * x[5]);
    const T rv = bv - (-iz * x[1] + l2v * x[2] + l3v * x[3] + l4v * x[4] - px * x[5]);
    h0 -= iz * ru, h1 -= iz * rv;
    h2 += l2u * ru + l2v * rv, h3 += l3u * ru + l3v * rv;
    h4 += l4u * ru + l4v * rv, h5 += py * ru - px * rv;
  }
};

/// Calls f.add(x, y, 1/Z, b_u, b_v, ...) for points 2j and 2j + 1 in the lanes
/// of `lanes`, and for an odd last point on `tail` (iz = 1/Z, taken once for both passes).
template <class Lanes, class Tail, class... Extra>
IBVS_INLINE void over_points(const VecX& s, const VecX& iz, const VecX& b, Lanes& lanes, Tail& tail, const Extra&... extra) {
  const Eigen::Index n = iz.size();
  Eigen::Index i = 0;
  for (; i + 1 < n; i += 2)
    lanes.add(V2{s[2 * i], s[2 * i + 2]}, V2{s[2 * i + 1], s[2 * i + 3]}, V2{iz[i], iz[i + 1]},
              V2{b[2 * i], b[2 * i + 2]}, V2{b[2 * i + 1], b[2 * i + 3]}, extra...);
  if (i < n) tail.add(s[2 * i], s[2 * i + 1], iz[i], b[2 * i], b[2 * i + 1], extra...);
}

/// Lane 0 + lane 1, + the odd point's term where there is one (two versions, so
/// an even count does not pay for adding zeros), for two sums p and q at once:
/// {p0 + p1, q0 + q1} in one vector addition, the same value per lane as the
/// scalar p[0] + p[1] (the transposes are two shuffles).
struct Even {
  V2 operator()(V2 p, V2 q, double, double) const { return V2{p[0], q[0]} + V2{p[1], q[1]}; }
};
struct Odd {
  V2 operator()(V2 p, V2 q, double tp, double tq) const { return (V2{p[0], q[0]} + V2{p[1], q[1]}) + V2{tp, tq}; }
};

/// Entries (i, j) and (i + 1, j) of a column-major matrix or vector from the two lanes.
template <class M>
void put(M& A, int i, int j, V2 v) {
  A(i, j) = v[0], A(i + 1, j) = v[1];
}

template <class Total>
IBVS_INLINE void assemble(const PointSums<V2>& p, const PointSums<double>& q, Total t, Mat6& A, Vec6& g) {
  // The 17 distinct sums of A's upper triangle and the 6 of g, paired so that
  // most pairs land in adjacent entries of a column.
  const V2 a00_22 = t(p.a00, p.a22, q.a00, q.a22), a02_12 = t(p.a02, p.a12, q.a02, q.a12);
  const V2 a03_13 = t(p.a03, p.a13, q.a03, q.a13), a23_33 = t(p.a23, p.a33, q.a23, q.a33);
  const V2 a04_44 = t(p.a04, p.a44, q.a04, q.a44), a24_34 = t(p.a24, p.a34, q.a24, q.a34);
  const V2 a05_15 = t(p.a05, p.a15, q.a05, q.a15), a45_55 = t(p.a45, p.a55, q.a45, q.a55);
  const V2 a35_g0 = t(p.a35, p.g0, q.a35, q.g0);
  const V2 g12 = t(p.g1, p.g2, q.g1, q.g2), g34 = t(p.g3, p.g4, q.g3, q.g4);
  const double g5 = t(p.g5, p.g5, q.g5, q.g5)[0];
  const double a00 = a00_22[0], a03 = a03_13[0];
  A(0, 0) = a00;
  put(A, 0, 1, V2{0, a00});  // A01 = 0, A11 = A00
  put(A, 0, 2, a02_12), A(2, 2) = a00_22[1];
  put(A, 0, 3, a03_13), put(A, 2, 3, a23_33);
  A(0, 4) = a04_44[0], A(1, 4) = -a03, put(A, 2, 4, a24_34), A(4, 4) = a04_44[1];
  put(A, 0, 5, a05_15), A(2, 5) = 0, A(3, 5) = a35_g0[0], put(A, 4, 5, a45_55);
  g << a35_g0[1], g12[0], g12[1], g34[0], g34[1], g5;
}

IBVS_INLINE void point_normal_equations(const VecX& s, const VecX& iz, const VecX& b, Mat6& A, Vec6& g) {
  PointSums<V2> p;
  PointSums<double> q;
  over_points(s, iz, b, p, q);
  if (iz.size() % 2)
    assemble(p, q, Odd{}, A, g);
  else
    assemble(p, q, Even{}, A, g);
}

template <class Total>
IBVS_INLINE Vec6 assemble(const PointResidual<V2>& p, const PointResidual<double>& q, Total t) {
  const V2 h01 = t(p.h0, p.h1, q.h0, q.h1), h23 = t(p.h2, p.h3, q.h2, q.h3), h45 = t(p.h4, p.h5, q.h4, q.h5);
  return Vec6(h01[0], h01[1], h23[0], h23[1], h45[0], h45[1]);
}

IBVS_INLINE Vec6 point_residual_normal(const VecX& s, const VecX& iz, const VecX& b, const Vec6& x) {
  PointResidual<V2> p;
  PointResidual<double> q;
  over_points(s, iz, b, p, q, x);
  return iz.size() % 2 ? assemble(p, q, Odd{}) : assemble(p, q, Even{});
}

/// The point path's fast part: A = L^T L and g = L^T b from the points' closed
/// forms, then the block solve with its refinement; false where it does not
/// apply. Flattened into one function per instruction set (isa.hpp), the same
/// operations in the same order on each (this unit is compiled with
/// -ffp-contract=off: no FMA on any path). AVX-512 VL gives the two-lane code
/// 32 registers, so the 23 sums do not spill: 5 % faster than the generic
/// path here. AVX2 alone measures 3 % slower than generic, so it takes the generic path.
IBVS_INLINE bool fast_points_body(const VecX& s, const VecX& iz, const VecX& b, Vec6& x) {
  Mat6 A;
  Vec6 g;
  point_normal_equations(s, iz, b, A, g);
  return block_solve(A, g, [&](const Vec6& xi) IBVS_LAMBDA_INLINE { return point_residual_normal(s, iz, b, xi); }, x);
}

using FastPoints = bool (*)(const VecX&, const VecX&, const VecX&, Vec6&);

[[gnu::flatten]] bool fast_points_generic(const VecX& s, const VecX& iz, const VecX& b, Vec6& x) {
  return fast_points_body(s, iz, b, x);
}
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
[[gnu::flatten]] __attribute__((target("avx512f,avx512vl"))) bool fast_points_avx512(const VecX& s, const VecX& iz,
                                                                                     const VecX& b, Vec6& x) {
  return fast_points_body(s, iz, b, x);
}
#endif

FastPoints fast_points(isa::Isa path) {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  if (path == isa::Isa::avx512) return fast_points_avx512;
#endif
  (void)path;
  return fast_points_generic;
}

}  // namespace

int PinvSolver::solve(const MatX6& L, const VecX& b, Vec6& x) {
  Mat6 A;
  Vec6 g;
  normal_equations(L, b, A, g);
  if (block_solve(A, g, [&](const Vec6& xi) { return residual_normal(L, b, xi); }, x)) {
    used_svd_ = false;
    used_blocks_ = true;
    return 6;
  }
  return solve_general(L, b, x);
}

int PinvSolver::solve_points(const VecX& s, const VecX& Z, const VecX& b, Vec6& x) {
  static const FastPoints best = fast_points(isa::best());
  return solve_points(s, Z, b, x, best);
}

int PinvSolver::solve_points(const VecX& s, const VecX& Z, const VecX& b, Vec6& x, isa::Isa path) {
  if (!isa::supported(path)) throw std::invalid_argument(fmt::format("this CPU has no {} path", isa::name(path)));
  return solve_points(s, Z, b, x, fast_points(path));
}

int PinvSolver::solve_points(const VecX& s, const VecX& Z, const VecX& b, Vec6& x, FastPath fast) {
  iz_ = Z.cwiseInverse();  // 1 / Z[i], as interaction_matrix() takes it (no allocation: sized at construction)
  if (fast(s, iz_, b, x)) {
    used_svd_ = false;
    used_blocks_ = true;
    return 6;
  }
  stack_interaction(s, Z, L_points_);
  return solve_general(L_points_, b, x);
}

int PinvSolver::solve_general(const MatX6& L, const VecX& b, Vec6& x) {
  used_blocks_ = false;
  // A = L^T L and g = L^T b as a sum of fixed-size rank-1 updates, row by row.
  Mat6 A = Mat6::Zero();
  Vec6 g = Vec6::Zero();
  for (Eigen::Index r = 0; r < L.rows(); ++r) {
    const Vec6 l = L.row(r).transpose();
    A.noalias() += l * l.transpose();
    g += b[r] * l;
  }
  Mat6 Ci;  // A^-1 = Ci^T Ci, so trace(A^-1) = ||Ci||_F^2
  if (cholesky_inverse_factor(A, Ci) && certified(1.0 / Ci.squaredNorm(), A.trace())) {
    x.noalias() = Ci.transpose() * (Ci * g);
    Vec6 Ltr = Vec6::Zero();  // one refinement step on the true residual: L^T (b - L x)
    for (Eigen::Index r = 0; r < L.rows(); ++r) {
      const Vec6 l = L.row(r).transpose();
      Ltr += (b[r] - l.dot(x)) * l;
    }
    x.noalias() += Ci.transpose() * (Ci * Ltr);
    used_svd_ = false;
    return 6;
  }
  return solve_svd(L, b, x);
}

int PinvSolver::solve_svd(const MatX6& L, const VecX& b, Vec6& x) {
  used_svd_ = true;
  L_ = L;  // same size as allocated: no allocation
  svd_.compute(L_);
  const auto& sv = svd_.singularValues();
  const double cut = kPinvThreshold * sv[0];
  int rank = 0;
  x.setZero();
  for (Eigen::Index i = 0; i < sv.size(); ++i) {  // min(rows, 6) values: fewer than 6 below 3 points
    if (!(sv[i] > cut)) break;
    x += (svd_.matrixU().col(i).dot(b) / sv[i]) * svd_.matrixV().col(i);
    ++rank;
  }
  return rank;
}

}  // namespace ibvs
