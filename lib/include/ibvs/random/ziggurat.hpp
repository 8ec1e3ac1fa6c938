#pragma once
// Standard normal draws by the ziggurat method (Marsaglia & Tsang 2000,
// "The Ziggurat Method for Generating Random Variables", 256 layers), from the
// trial's own Rng: one 64-bit draw per normal ~99% of the time, a quarter of
// the polar method's cost (Rng::normal, beside it in random/). The in-trial
// draws take it: pixel and actuation noise, the gpf's depth samples. The
// gpf's particles have a vectorized stream of their own, dispatched per
// instruction set with its kernels (estimation/gpf_kernels.cpp,
// docs/gpf-kernels.md). Deterministic for a given Rng state, like everything
// else drawn in a trial.
#include <cmath>
#include <cstdint>

#include "ibvs/random/rng.hpp"

namespace ibvs::ziggurat {

inline constexpr int kLayers = 256;
inline constexpr double kR = 3.6541528853610088;  // start of the tail
inline constexpr double kV = 4.92867323399e-3;    // area of each layer (f unnormalized)

struct Tables {
  double x[kLayers + 1];    // layer edges: x[0] = V / f(R), x[1] = R, ..., x[256] = 0
  double f[kLayers + 1];    // f(x[i]) = exp(-x[i]^2 / 2)
  double ratio[kLayers];    // x[i+1] / x[i]: below it a draw is inside the curve
};
const Tables& tables();

/// The slow path (wedges and tail), taken about 1% of the time.
double normal_slow(Rng& rng, const Tables& t, int i, double u);

/// One N(0, 1) draw.
inline double normal(Rng& rng, const Tables& t = tables()) {
  const std::uint64_t b = rng.bits();
  const int i = static_cast<int>(b & (kLayers - 1));
  // Bits 11..63 as a signed uniform in [-1, 1): independent of the layer bits.
  const double u = static_cast<double>(static_cast<std::int64_t>(b) >> 11) * 0x1.0p-52;
  if (std::abs(u) < t.ratio[i]) return u * t.x[i];
  return normal_slow(rng, t, i, u);
}

/// One N(0, 1) draw from 32 random bits (8 layer bits, 24 for a signed uniform
/// with 23-bit resolution: plenty for particles, and half the generator calls).
inline double normal32(Rng& rng, const Tables& t, std::uint32_t b) {
  const int i = static_cast<int>(b & (kLayers - 1));
  const double u = static_cast<double>(static_cast<std::int32_t>(b) >> 8) * 0x1.0p-23;
  if (std::abs(u) < t.ratio[i]) return u * t.x[i];
  return normal_slow(rng, t, i, u);
}

/// Fills out[0..n) with N(0, 1) draws, two per 64-bit draw.
inline void fill_normal(Rng& rng, double* out, long n) {
  const Tables& t = tables();
  long j = 0;
  for (; j + 1 < n; j += 2) {
    const std::uint64_t b = rng.bits();
    out[j] = normal32(rng, t, static_cast<std::uint32_t>(b));
    out[j + 1] = normal32(rng, t, static_cast<std::uint32_t>(b >> 32));
  }
  if (j < n) out[j] = normal(rng, t);
}

}  // namespace ibvs::ziggurat
