#pragma once
// Runs trials: one trial from (config, index) alone (run_one), and any list of
// (cell, trial) jobs on OpenMP threads, handing the rows back in list order
// through a bounded reorder buffer so that memory stays flat (run_jobs).
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <vector>

#include "ibvs/experiment/planning/jobs.hpp"
#include "ibvs/io/dir.hpp"
#include "ibvs/scenario/config.hpp"
#include "ibvs/experiment/records/trial_row.hpp"
#include "ibvs/sim/trial.hpp"

namespace ibvs::experiment {

/// The metrics that compare depth estimators over one trial's rows (README,
/// "Metrics"): when the mean depth error settles below 5 % and 1 %, and the
/// normalized estimation error squared of the estimators that report zstd.
class DepthMetrics {
 public:
  void reset() { *this = DepthMetrics{}; }
  /// One row k (rows come in order k = 0, 1, ...): the mean over the points of
  /// 100 |zhat - z| / z, and each point's zhat, true z and zstd.
  void add(int k, double mean_error_pct, const VecX& zhat, const VecX& z, const VecX& zstd);
  /// The first iteration from which the mean depth error stays below pct % up
  /// to the last row (0 when it always was); none when the last row is not below.
  std::optional<int> settle(double pct) const;
  /// Mean over rows and points with a finite zstd > 0 of ((zhat - z) / zstd)^2;
  /// NaN when the estimator reports no uncertainty.
  double nees_mean() const { return nees_n_ ? nees_sum_ / static_cast<double>(nees_n_) : TrialRow::nan; }

  static constexpr double kThresholds[2] = {5.0, 1.0};  // %, the trials.csv columns

 private:
  int last_k_ = -1;
  double last_error_ = TrialRow::nan;
  int last_above_[2] = {-1, -1};  // last k whose error was >= each threshold
  double nees_sum_ = 0;
  long long nees_n_ = 0;
};

/// Watches a trial's rows for the per-trial statistics and passes them on to
/// an optional trace sink. Buffers are sized once per workspace.
class RowObserver final : public TraceSink {
 public:
  explicit RowObserver(Eigen::Index n_points) : sorted_(n_points) {}
  void start(TraceSink* next) {
    next_ = next, rows_ = 0, sum_mean_ = 0, first_px_ = TrialRow::nan;
    metrics_.reset();
  }
  void row(const Trial& t) override;
  const DepthMetrics& metrics() const { return metrics_; }
  /// Median and 90th percentile over the points of the last row's depth errors
  /// (the workspace's depth_err).
  std::pair<double, double> point_percentiles(const VecX& depth_err);
  double time_mean() const { return rows_ ? sum_mean_ / rows_ : TrialRow::nan; }
  double first_error_norm_px() const { return first_px_; }

 private:
  VecX sorted_;
  TraceSink* next_ = nullptr;
  long long rows_ = 0;
  double sum_mean_ = 0, first_px_ = TrialRow::nan;
  DepthMetrics metrics_;
};

/// One thread's buffers for one config: reused across its trials.
struct TrialWorker {
  explicit TrialWorker(const Config& c) : ws(c), obs(c.points.cols()) {}
  Workspace ws;
  RowObserver obs;
};

/// Trial k of config c: draws its start (draw.hpp), runs it, and turns every
/// failure (an exception, no possible start) into a row with a reason. Never throws
/// for a trial's own faults. `trace` receives the rows; `stop` interrupts the trial.
TrialRow run_one(const Config& c, TrialWorker& w, std::uint64_t k, TraceSink* trace = nullptr,
                 const std::atomic<bool>* stop = nullptr);

/// Holds items that arrive out of order and releases them in order 0, 1, 2, ...
/// Not thread-safe: the caller serializes put().
template <class T>
class ReorderBuffer {
 public:
  explicit ReorderBuffer(std::size_t first = 0) : next_(first) {}
  /// Adds item i and calls emit(j, item_j) for every item j now next in order.
  template <class Emit>
  void put(std::size_t i, T&& item, Emit&& emit) {
    if (i != next_) {
      pending_.emplace(i, std::move(item));
      return;
    }
    emit(i, item);
    ++next_;
    for (auto it = pending_.begin(); it != pending_.end() && it->first == next_; it = pending_.erase(it), ++next_)
      emit(it->first, it->second);
  }
  std::size_t next() const { return next_; }
  std::size_t pending() const { return pending_.size(); }

 private:
  std::map<std::size_t, T> pending_;
  std::size_t next_;
};

struct EngineOptions {
  int threads = 0;                               // 0: OpenMP's default (OMP_NUM_THREADS or the cores)
  const std::atomic<bool>* stop = nullptr;       // set: start no new job, let running ones finish
  const std::atomic<bool>* hard_stop = nullptr;  // set: interrupt running trials too
  io::Dir trace_dir;                                           // where traces go (DIR/traces)
  std::function<std::string(const Job&)> trace_name;          // empty: no traces
  bool overwrite_traces = false;
  std::size_t window = 0;  // most rows held out of order (0: 256 per thread)
};

struct EngineResult {
  std::size_t dispensed = 0;  // jobs started: always the prefix [0, dispensed) of the list
  int threads = 1;
};

/// Runs jobs on OpenMP threads (one TrialWorker per thread, made for the cell
/// of its job and kept while the thread stays on that cell; work handed out one job at a time from a shared counter, i.e.
/// dynamic scheduling). on_row(i, row) is called for i = 0, 1, ... in order,
/// one call at a time; an exception from it stops the run and is rethrown here.
EngineResult run_jobs(std::span<const Config* const> cells, const JobList& jobs, const EngineOptions& o,
                      const std::function<void(std::size_t, const TrialRow&)>& on_row);

}  // namespace ibvs::experiment
