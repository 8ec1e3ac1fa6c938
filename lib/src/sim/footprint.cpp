#include "ibvs/sim/footprint.hpp"

#include <algorithm>
#include <limits>

#include <fmt/format.h>

#include "ibvs/platform/threads.hpp"
#include <omp.h>
#include <sys/resource.h>
#include <unistd.h>

#include "ibvs/config/diagnostics.hpp"
#include "ibvs/estimation/registry.hpp"

namespace ibvs {

namespace {

constexpr std::uint64_t kDouble = sizeof(double);
/// Doubles per point in a Workspace, rounded up: X_c 3, s_true, uv, s, e, s_star 2 each,
/// z, z_star, zhat, zstd, depth_err, unc 1 each, L, L*, L_mean 12 each, the pseudo-inverse's
/// SVD and copies of L about 61 (thin U, its QR preconditioner, L_, L_points_, 1/Z), the
/// trial's points 3: 119.
constexpr std::uint64_t kDoublesPerPoint = 128;
/// A double's longest shortest-round-trip form ("-2.2250738585072014e-308") and its comma.
constexpr std::uint64_t kFieldBytes = 25;
/// Trace columns besides the per-point ones (the spec's 16: iteration, time, errors,
/// v, t, theta-u; then true_error_norm_px, excitation, null_velocity_norm, cond_L).
constexpr std::uint64_t kFixedColumns = 20;
constexpr std::uint64_t kPerPointColumns = 5;  // u, v, z, zhat, zstd
/// Per-point estimator state allowed for when an estimator declares none (a 3-vector
/// mean and 3x3 covariance and a few scalars).
constexpr std::uint64_t kEstimatorDoublesPerPoint = 32;
/// What a summary keeps per trial (the real values for the percentiles), up to
/// kStatsExactTrials per cell (QuantileSketch::kExactLimit in experiment/records/stats.hpp);
/// past that the values are binned: an allowance of 65,536 buckets of 64 bytes for each
/// of the three real quantities (1,024 buckets per binade: values over 64 binades),
/// whatever the trial count (docs/performance.md).
constexpr std::uint64_t kStatsBytesPerTrial = 2 * kDouble;
constexpr std::uint64_t kStatsExactTrials = std::uint64_t{1} << 16;
constexpr std::uint64_t kStatsSketchBytes = 3 * 65536 * 64;

std::uint64_t sat_mul(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a) return std::numeric_limits<std::uint64_t>::max();
  return a * b;
}
std::uint64_t sat_add(std::uint64_t a, std::uint64_t b) {
  return b > std::numeric_limits<std::uint64_t>::max() - a ? std::numeric_limits<std::uint64_t>::max() : a + b;
}

const EstimatorInfo* info_of(const Config& c) { return find_estimator(c.estimator_type); }

/// Extra trace columns per point allowed for (gpf's ess and ekf's nis are one each);
/// the estimator's own list is known only once it is built.
constexpr std::uint64_t kExtraColumns = 2;

}  // namespace

std::string format_bytes(std::uint64_t b) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  double x = static_cast<double>(b);
  int u = 0;
  while (x >= 1024 && u < 6) x /= 1024, ++u;
  return u == 0 ? fmt::format("{} B", b) : fmt::format("{:.3g} {}", x, units[u]);
}

Footprint footprint(const Config& c) {
  Footprint f;
  const auto n = static_cast<std::uint64_t>(std::max<Eigen::Index>(c.points.cols(), 0));
  const EstimatorInfo* info = info_of(c);
  static const nlohmann::json kEmpty = nlohmann::json::object();
  const nlohmann::json* block = &kEmpty;
  if (auto it = c.resolved.find("estimator"); it != c.resolved.end() && it->is_object()) block = &*it;
  f.estimator_bytes = info && info->state_bytes ? info->state_bytes(*block, static_cast<Eigen::Index>(n))
                                                : sat_mul(n, kEstimatorDoublesPerPoint * kDouble);
  const std::uint64_t extras = kExtraColumns;
  // Plus a fixed allowance: the allocator rounds each large buffer up to whole pages.
  constexpr std::uint64_t kSlack = 64 * 1024;
  f.workspace_bytes = sat_add(sat_add(sat_mul(n, (kDoublesPerPoint + extras) * kDouble), f.estimator_bytes), kSlack);
  f.trace_rows = static_cast<std::uint64_t>(std::max(c.max_iterations, 0)) + 1;
  f.trace_row_bytes = kFieldBytes * (kFixedColumns + n * (kPerPointColumns + extras));
  return f;
}

Estimate estimate(std::span<const Config* const> cells, const RunPlan& plan) {
  Estimate e;
  std::uint64_t widest = 0;  // the largest workspace: each thread holds one at a time
  std::string widest_detail;
  std::uint64_t stats = 0;
  for (const Config* c : cells) {
    const Footprint f = footprint(*c);
    const std::uint64_t trials = std::max<std::uint64_t>(c->monte_carlo.trials, 1);
    e.trials = sat_add(e.trials, plan.keep_trial_stats ? trials : 1);
    if (plan.keep_trial_stats)
      stats = sat_add(stats, sat_add(sat_mul(std::min(trials, kStatsExactTrials), kStatsBytesPerTrial),
                                     trials > kStatsExactTrials ? kStatsSketchBytes : 0));
    if (f.workspace_bytes > widest) {
      widest = f.workspace_bytes;
      widest_detail = fmt::format("{} points, estimator {} {}", c->points.cols(), c->estimator_type,
                                  format_bytes(f.estimator_bytes));
    }
    if (plan.traces) {
      const std::uint64_t n_traces = plan.keep_trial_stats ? trials : 1;
      e.trace_bytes = sat_add(e.trace_bytes, sat_mul(n_traces, f.trace_bytes()));
      if (e.trace_detail.empty())
        e.trace_detail = fmt::format("{} trace{} of up to {} rows x {} (max_iterations {})", n_traces,
                                     n_traces == 1 ? "" : "s", f.trace_rows, format_bytes(f.trace_row_bytes),
                                     c->max_iterations);
    }
  }
  if (cells.size() > 1 && plan.traces) e.trace_detail += fmt::format(" in the first of {} cells", cells.size());
  const int requested = platform::thread_count(plan.threads);
  e.threads = static_cast<int>(std::clamp<std::uint64_t>(e.trials, 1, static_cast<std::uint64_t>(std::max(requested, 1))));
  e.memory_bytes = sat_add(sat_mul(static_cast<std::uint64_t>(e.threads), widest), stats);
  e.memory_detail = fmt::format("{} thread{} x {} workspace ({}){}", e.threads, e.threads == 1 ? "" : "s",
                                format_bytes(widest), widest_detail,
                                stats ? fmt::format(" + {} for {} trial results", format_bytes(stats), e.trials) : "");
  return e;
}

Limits default_limits() {
  Limits l;
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  l.memory_bytes = pages > 0 && page > 0 ? sat_mul(static_cast<std::uint64_t>(pages), static_cast<std::uint64_t>(page))
                                         : std::numeric_limits<std::uint64_t>::max();
  for (int res : {RLIMIT_AS, RLIMIT_DATA}) {
    rlimit r{};
    if (::getrlimit(res, &r) == 0 && r.rlim_cur != RLIM_INFINITY)
      l.memory_bytes = std::min<std::uint64_t>(l.memory_bytes, r.rlim_cur);
  }
  return l;
}

void check_limits(const Estimate& e, const Limits& limits, const std::string& file, bool allow_large) {
  if (allow_large) return;
  std::vector<config::Diagnostic> items;
  if (e.memory_bytes > limits.memory_bytes)
    items.push_back({"", fmt::format("this run needs about {} of memory ({}), more than the {} this machine allows; "
                                     "use fewer threads, points or particles, or pass {} to try anyway",
                                     format_bytes(e.memory_bytes), e.memory_detail, format_bytes(limits.memory_bytes),
                                     kAllowLargeFlag)});
  if (e.trace_bytes > limits.trace_bytes)
    items.push_back({"", fmt::format("the traces can reach {} ({}), more than the limit of {}; lower "
                                     "control.max_iterations or the trial count, or pass {} to write them anyway",
                                     format_bytes(e.trace_bytes), e.trace_detail, format_bytes(limits.trace_bytes),
                                     kAllowLargeFlag)});
  if (!items.empty()) throw config::ConfigError(file, std::move(items));
}

void check_footprint(std::span<const Config* const> cells, const RunPlan& plan, const std::string& file,
                     bool allow_large) {
  if (!allow_large) check_limits(estimate(cells, plan), default_limits(), file, false);
}

void check_footprint(const Config& c, const RunPlan& plan, const std::string& file, bool allow_large) {
  const Config* one[] = {&c};
  check_footprint(one, plan, file, allow_large);
}

}  // namespace ibvs
