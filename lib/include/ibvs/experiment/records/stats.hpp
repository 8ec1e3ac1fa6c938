#pragma once
// Summary statistics of a set of trial rows (one Monte Carlo run or one sweep
// cell). Keeps two doubles per trial for the exact percentiles; rows themselves
// are not kept.
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "ibvs/experiment/records/trial_row.hpp"

namespace ibvs::experiment {

/// The p-quantile (p in [0, 1]) by linear interpolation between closest ranks
/// (numpy's default); NaN for no values.
double quantile(std::vector<double> v, double p);
/// Wilson score interval of a binomial proportion k/n (95 % for z = 1.96); [0, 1] for n = 0.
std::pair<double, double> wilson_interval(std::uint64_t k, std::uint64_t n, double z = 1.959963984540054);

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
  const std::vector<double>& iterations() const { return iterations_; }
  /// Final depth_error_pct_mean of the decided trials that produced a row.
  const std::vector<double>& depth_errors() const { return depth_errors_; }
  /// depth_settle_5pct / depth_settle_1pct of those trials that settled (j = 0: 5 %, 1: 1 %);
  /// the others never did (their count is depth_errors().size() minus this size).
  const std::vector<double>& settle(int j) const { return settle_[static_cast<std::size_t>(j)]; }
  /// nees_mean of the decided trials whose estimator reports zstd.
  const std::vector<double>& nees() const { return nees_; }
  /// final_true_error_norm_px of the decided trials that produced a row.
  const std::vector<double>& true_errors() const { return true_errors_; }

 private:
  std::uint64_t done_ = 0, redraws_ = 0;
  std::array<std::uint64_t, kOutcomes> counts_{};
  std::vector<double> iterations_, depth_errors_, nees_, true_errors_;
  std::array<std::vector<double>, 2> settle_;
};

}  // namespace ibvs::experiment
