#pragma once
// Summary statistics of a set of trial rows (one Monte Carlo run or one sweep
// cell), in memory that does not grow with the trial count: integer values
// (iterations, settle iterations) as counts per value, real values exactly up
// to QuantileSketch::kExactLimit of them and by a log-linear histogram beyond
// (docs/performance.md, "Statistics in flat memory"). Rows themselves are not kept.
#include <array>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "ibvs/experiment/records/trial_row.hpp"

namespace ibvs::experiment {

/// The p-quantile (p in [0, 1]) by linear interpolation between closest ranks
/// (numpy's default); NaN for no values.
double quantile(std::vector<double> v, double p);
/// Wilson score interval of a binomial proportion k/n (95 % for z = 1.96); [0, 1] for n = 0.
std::pair<double, double> wilson_interval(std::uint64_t k, std::uint64_t n, double z = 1.959963984540054);

/// Non-negative integers as a count per value: values below kDenseLimit in a
/// vector indexed by value (at most 512 KiB), larger ones in a map, so memory
/// is O(min(largest value, kDenseLimit) + distinct large values), never per
/// trial; quantiles equal to those of the sorted values, bit for bit.
class IntHistogram {
 public:
  static constexpr int kDenseLimit = 1 << 16;

  void add(int v);  // v >= 0 (negative values count as 0)
  std::uint64_t size() const { return n_; }
  bool empty() const { return n_ == 0; }
  /// The k-th smallest value (0-based, k < size()).
  double nth(std::uint64_t k) const;

 private:
  std::vector<std::uint64_t> counts_;     // values < kDenseLimit
  std::map<int, std::uint64_t> sparse_;  // values >= kDenseLimit
  std::uint64_t n_ = 0;
};
double quantile(const IntHistogram& h, double p);

/// Real values for quantiles. Up to kExactLimit values are kept and the
/// quantiles are exact (those of quantile(std::vector)); past that every value
/// goes into a log-linear histogram: a finite double falls into the bucket of
/// its sign, exponent and leading kMantissaBits mantissa bits, read as the
/// middle of that bucket. The k-th smallest value is then off by at most
/// kRelativeError of itself (|v| >= 2^-1022; below that by less than 2^-1032),
/// so is a quantile of non-negative values (an interpolation of two of them).
/// Buckets are pure bit operations: the state, hence every quantile, depends
/// only on the multiset of values added, not on their order or the machine.
class QuantileSketch {
 public:
  static constexpr std::size_t kExactLimit = std::size_t{1} << 16;
  static constexpr int kMantissaBits = 10;
  static constexpr double kRelativeError = 1.0 / (1 << (kMantissaBits + 1));  // 2^-11 = 0.049 %

  void add(double v);
  std::uint64_t size() const { return n_; }
  bool empty() const { return n_ == 0; }
  /// Whether quantiles are still exact (size() <= kExactLimit).
  bool exact() const { return n_ <= kExactLimit; }
  /// Distinct buckets in use (0 while exact): the sketch's memory is about 64 bytes each.
  std::size_t buckets() const { return buckets_.size(); }
  /// The k-th smallest value (0-based, k < size()), within the bound once not exact;
  /// NaNs sort after +inf.
  double nth(std::uint64_t k) const;
  double quantile(double p) const;

 private:
  void bin(double v);

  std::vector<double> exact_;                       // while exact()
  std::map<std::uint64_t, std::uint64_t> buckets_;  // order-preserving key >> shift -> count
  std::uint64_t n_ = 0, nan_ = 0;
};
inline double quantile(const QuantileSketch& s, double p) { return s.quantile(p); }

class CellStats {
 public:
  void add(const TrialRow& r);

  std::uint64_t done() const { return done_; }
  std::uint64_t count(Outcome o) const { return counts_[static_cast<std::size_t>(o)]; }
  std::uint64_t successes() const { return count(Outcome::converged); }
  /// Trials with a verdict: done less interrupted ones.
  std::uint64_t decided() const { return done_ - count(Outcome::interrupted); }
  std::uint64_t redraws() const { return redraws_; }
  /// converged / decided (NaN when nothing was decided).
  double success_rate() const;
  std::pair<double, double> success_interval() const { return wilson_interval(successes(), decided()); }
  /// Iterations of the converged trials.
  const IntHistogram& iterations() const { return iterations_; }
  /// Final depth_error_pct_mean of the decided trials that produced a row.
  const QuantileSketch& depth_errors() const { return depth_errors_; }
  /// depth_settle_5pct / depth_settle_1pct of those trials that settled (j = 0: 5 %, 1: 1 %);
  /// the others never did (their count is depth_errors().size() minus this size).
  const IntHistogram& settle(int j) const { return settle_[static_cast<std::size_t>(j)]; }
  /// nees_mean of the decided trials whose estimator reports zstd.
  const QuantileSketch& nees() const { return nees_; }
  /// final_true_error_norm_px of the decided trials that produced a row.
  const QuantileSketch& true_errors() const { return true_errors_; }

 private:
  std::uint64_t done_ = 0, redraws_ = 0;
  std::array<std::uint64_t, kOutcomes> counts_{};
  IntHistogram iterations_;
  QuantileSketch depth_errors_, nees_, true_errors_;
  std::array<IntHistogram, 2> settle_;
};

}  // namespace ibvs::experiment
