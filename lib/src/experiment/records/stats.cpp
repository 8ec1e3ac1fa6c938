#include "ibvs/experiment/records/stats.hpp"

#include <algorithm>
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

void CellStats::add(const TrialRow& r) {
  ++done_;
  ++counts_[static_cast<std::size_t>(r.outcome)];
  redraws_ += static_cast<std::uint64_t>(r.redraws);
  if (r.outcome == Outcome::converged) iterations_.push_back(r.iterations);
  if (r.outcome == Outcome::interrupted || r.outcome == Outcome::error || r.rows == 0) return;
  depth_errors_.push_back(r.depth_error_pct_mean);
  true_errors_.push_back(r.final_true_error_norm_px);
  if (std::isfinite(r.nees_mean)) nees_.push_back(r.nees_mean);
  if (r.depth_settle_5pct) settle_[0].push_back(*r.depth_settle_5pct);
  if (r.depth_settle_1pct) settle_[1].push_back(*r.depth_settle_1pct);
}

double CellStats::success_rate() const {
  return decided() ? static_cast<double>(successes()) / static_cast<double>(decided()) : TrialRow::nan;
}

}  // namespace ibvs::experiment
