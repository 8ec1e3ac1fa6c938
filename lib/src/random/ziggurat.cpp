#include "ibvs/random/ziggurat.hpp"

namespace ibvs::ziggurat {

namespace {
double f(double x) { return std::exp(-0.5 * x * x); }

Tables make_tables() {
  Tables t{};
  t.x[0] = kV / f(kR);
  t.x[1] = kR;
  // Equal areas: x[i] (f(x[i+1]) - f(x[i])) = V.
  for (int i = 1; i < kLayers - 1; ++i) t.x[i + 1] = std::sqrt(-2.0 * std::log(f(t.x[i]) + kV / t.x[i]));
  t.x[kLayers] = 0;
  for (int i = 0; i <= kLayers; ++i) t.f[i] = f(t.x[i]);
  for (int i = 0; i < kLayers; ++i) t.ratio[i] = t.x[i + 1] / t.x[i];
  return t;
}
}  // namespace

const Tables& tables() {
  static const Tables t = make_tables();
  return t;
}

double normal_slow(Rng& rng, const Tables& t, int i, double u) {
  for (;;) {
    if (i == 0) {
      // The tail beyond R (Marsaglia 1964): x = -ln(u1)/R until -2 ln(u2) > x^2.
      double x, y;
      do {
        x = -std::log(1.0 - rng.uniform()) / kR;
        y = -std::log(1.0 - rng.uniform());
      } while (2.0 * y < x * x);
      return u < 0 ? -(kR + x) : kR + x;
    }
    const double x = u * t.x[i];
    // Wedge of layer i: heights between f(x[i]) and f(x[i+1]).
    if (t.f[i] + rng.uniform() * (t.f[i + 1] - t.f[i]) < f(x)) return x;
    const std::uint64_t b = rng.bits();
    i = static_cast<int>(b & (kLayers - 1));
    u = static_cast<double>(static_cast<std::int64_t>(b) >> 11) * 0x1.0p-52;
    if (std::abs(u) < t.ratio[i]) return u * t.x[i];
  }
}

}  // namespace ibvs::ziggurat
