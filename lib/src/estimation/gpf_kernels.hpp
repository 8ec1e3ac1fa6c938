#pragma once
// The gpf's particle loop as kernels over raw double arrays (structure of
// arrays: d0, d1, d2, lw, w of M each), compiled once per instruction set in
// gpf_kernels.cpp and chosen at run time (docs/gpf-kernels.md). Only raw
// pointers and plain structs cross this boundary: no Eigen type may pass
// between units compiled for different instruction sets.
//
// Every path gives the same bits: the unit is compiled with -ffp-contract=off,
// every sum uses the same four interleaved partial sums combined in the same
// order (the order of Eigen 3.4's packet reduction with SSE2, so the seeded
// results of the Eigen-expression code are kept), and exp is a fixed sequence
// of IEEE operations (the Cephes rational approximation of Eigen's packet exp).
#include <cstdint>

#include "ibvs/platform/isa.hpp"

namespace ibvs::gpf_kernels {

/// The weighted sums a stage needs: W = sum w, W2 = sum w^2, s_a = sum w d_a,
/// s_ab = sum w d_a d_b (computed as (w d_a) d_b, and w (d_a d_a) on the diagonal).
struct Moments {
  double W, W2, s0, s1, s2, s00, s11, s22, s01, s02, s12;
};

/// Inputs of the first pass: the Cholesky factor L (lower, row-major
/// l00, l10, l11, l20, l21, l22), the belief's mean m, the measurement s,
/// the pixel scales kx = fx / sigma, ky = fy / sigma.
struct Sample {
  double l00, l10, l11, l20, l21, l22;
  double m0, m1, m2;
  double sx, sy, kx, ky;
  double min_depth;  // cartesian: samples with Z <= min_depth get -inf
};

using Isa = isa::Isa;
inline constexpr int kIsas = isa::kCount;

struct Table {
  /// Pass 1: d = L n (n = normals, three blocks of M), lw = the log-likelihood of
  /// s for the samples m + d (-inf behind the camera); returns max lw, first argmax in *best.
  double (*sample_inverse_depth)(const Sample&, const double* n, long M, double* d0, double* d1, double* d2,
                                 double* lw, long* best);
  double (*sample_cartesian)(const Sample&, const double* n, long M, double* d0, double* d1, double* d2,
                             double* lw, long* best);
  /// w = exp(a (lw - mx)); returns W and W2 only.
  void (*weights)(const double* lw, long M, double mx, double a, double* w, double* W, double* W2);
  /// Pass 2: w = exp(a (lw - mx)) and every weighted sum.
  void (*weights_moments)(const double* lw, const double* d0, const double* d1, const double* d2, long M,
                          double mx, double a, double* w, Moments* out);
  /// out[0..n) = N(0, 1) draws of the stream keyed by (k0, k1) (docs/gpf-kernels.md):
  /// 16 xoshiro128++ lanes, single-precision Box-Muller; a function of (k0, k1, n) only, a prefix of
  /// any longer fill, the same bits on every path.
  void (*normals)(std::uint64_t k0, std::uint64_t k1, double* out, long n);
  /// The sums of the normals a, b, c (three blocks of M) for moment matching:
  /// out = {sum a, sum b, sum c, sum a^2, sum b^2, sum c^2, sum ab, sum ac, sum bc}.
  void (*normal_sums)(const double* n, long M, double* out);
};

/// Whether this CPU runs a path, the best supported one (chosen once; IBVS_ISA
/// or IBVS_GPF_ISA caps it) and its name: ibvs/platform/isa.hpp.
using isa::best;
using isa::name;
using isa::supported;
/// The kernels of one path (must be supported).
const Table& table(Isa isa);
const Table& dispatch();

/// The exp of the kernels, one value (the same bits as every path's).
double exp_fixed(double x);
/// The normals' transform on 16 lanes of words a, b (the generic path's code): lane l's
/// pair in x[l], y[l]. For tests of chosen words (u = 1, the smallest u).
void box_muller_fixed(const std::uint32_t* a, const std::uint32_t* b, double* x, double* y);

}  // namespace ibvs::gpf_kernels
