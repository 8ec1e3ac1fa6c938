#include "ibvs/experiment/records/stats.hpp"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>

namespace ibvs::experiment {

double quantile(std::vector<double> v, double p) {
  if (v.empty()) return TrialRow::nan;
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

std::pair<double, double> wilson_interval(std::uint64_t k, std::uint64_t n, double z) {
  if (n == 0) return {0.0, 1.0};
  const double nn = static_cast<double>(n), p = static_cast<double>(k) / nn, z2 = z * z;
  const double centre = (p + z2 / (2 * nn)) / (1 + z2 / nn);
  const double half = z / (1 + z2 / nn) * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

namespace {

/// The same interpolation as quantile(std::vector) on values known by rank.
template <class Nth>
double interpolate(std::uint64_t n, double p, const Nth& nth) {
  if (n == 0) return TrialRow::nan;
  const double pos = p * static_cast<double>(n - 1);
  const auto lo = static_cast<std::uint64_t>(std::floor(pos));
  const std::uint64_t hi = std::min(lo + 1, n - 1);
  const double a = nth(lo), b = nth(hi);
  return a + (pos - static_cast<double>(lo)) * (b - a);
}

// Order-preserving map of doubles (NaN aside) to unsigned integers: flip every
// bit of a negative value, the sign bit of a positive one.
constexpr std::uint64_t kSign = std::uint64_t{1} << 63;
constexpr int kShift = 52 - QuantileSketch::kMantissaBits;  // keep sign, exponent and leading mantissa bits
std::uint64_t key_of(double v) {
  const auto u = std::bit_cast<std::uint64_t>(v);
  return (u & kSign) ? ~u : (u | kSign);
}
double value_of(std::uint64_t key) { return std::bit_cast<double>((key & kSign) ? (key & ~kSign) : ~key); }
const std::uint64_t kZeroBucket = key_of(0.0) >> kShift;

/// The middle of a bucket (0 for the one holding +0; an infinity for theirs).
double representative(std::uint64_t bucket) {
  if (bucket == kZeroBucket) return 0.0;
  const std::uint64_t lo = bucket << kShift, hi = lo | ((std::uint64_t{1} << kShift) - 1);
  const double a = value_of(lo), b = value_of(hi);
  if (std::isinf(a) || std::isinf(b)) return std::isinf(a) ? a : b;  // the rest of the bucket is NaN bit patterns
  return a + 0.5 * (b - a);
}

}  // namespace

void IntHistogram::add(int v) {
  assert(v >= 0);
  ++n_;
  if (v >= kDenseLimit) {
    ++sparse_[v];
    return;
  }
  const auto i = static_cast<std::size_t>(std::max(v, 0));
  if (i >= counts_.size()) counts_.resize(i + 1, 0);
  ++counts_[i];
}

double IntHistogram::nth(std::uint64_t k) const {
  std::uint64_t seen = 0;
  for (std::size_t v = 0; v < counts_.size(); ++v)
    if ((seen += counts_[v]) > k) return static_cast<double>(v);
  for (const auto& [v, count] : sparse_)
    if ((seen += count) > k) return static_cast<double>(v);
  return TrialRow::nan;
}

double quantile(const IntHistogram& h, double p) {
  return interpolate(h.size(), p, [&](std::uint64_t k) { return h.nth(k); });
}

void QuantileSketch::bin(double v) {
  if (std::isnan(v)) {
    ++nan_;
    return;
  }
  if (v == 0) v = 0.0;  // -0 with +0
  ++buckets_[key_of(v) >> kShift];
}

void QuantileSketch::add(double v) {
  ++n_;
  if (n_ <= kExactLimit) {
    exact_.push_back(v);
    return;
  }
  if (!exact_.empty()) {  // the first value past the limit: every value goes to the buckets
    for (double x : exact_) bin(x);
    std::vector<double>().swap(exact_);
  }
  bin(v);
}

double QuantileSketch::nth(std::uint64_t k) const {
  if (k >= n_) return TrialRow::nan;
  if (exact()) {
    std::vector<double> v = exact_;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[static_cast<std::size_t>(k)];
  }
  std::uint64_t seen = 0;
  for (const auto& [bucket, count] : buckets_)
    if ((seen += count) > k) return representative(bucket);
  return TrialRow::nan;  // among the NaNs
}

double QuantileSketch::quantile(double p) const {
  if (exact()) return experiment::quantile(exact_, p);
  return interpolate(n_, p, [&](std::uint64_t k) { return nth(k); });
}

void CellStats::add(const TrialRow& r) {
  ++done_;
  ++counts_[static_cast<std::size_t>(r.outcome)];
  redraws_ += static_cast<std::uint64_t>(r.redraws);
  if (r.outcome == Outcome::converged) iterations_.add(r.iterations);
  if (r.outcome == Outcome::interrupted || r.outcome == Outcome::error || r.rows == 0) return;
  depth_errors_.add(r.depth_error_pct_mean);
  true_errors_.add(r.final_true_error_norm_px);
  if (std::isfinite(r.nees_mean)) nees_.add(r.nees_mean);
  if (r.depth_settle_5pct) settle_[0].add(*r.depth_settle_5pct);
  if (r.depth_settle_1pct) settle_[1].add(*r.depth_settle_1pct);
}

double CellStats::success_rate() const {
  return decided() ? static_cast<double>(successes()) / static_cast<double>(decided()) : TrialRow::nan;
}

}  // namespace ibvs::experiment
