#include "ibvs/experiment/engines/runner.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>

#include <fmt/format.h>
#include <omp.h>

#include "ibvs/experiment/planning/draw.hpp"
#include "ibvs/io/atomic_file.hpp"
#include "ibvs/io/trace_writer.hpp"
#include "ibvs/platform/threads.hpp"

namespace ibvs::experiment {

std::string_view to_string(Outcome o) {
  switch (o) {
    case Outcome::converged: return "converged";
    case Outcome::max_iterations: return "max_iterations";
    case Outcome::feature_lost: return "feature_lost";
    case Outcome::diverged: return "diverged";
    case Outcome::error: return "error";
    case Outcome::interrupted: return "interrupted";
  }
  return "error";
}

namespace {

/// Linear interpolation between closest ranks of sorted values (numpy's default).
double sorted_quantile(const double* v, Eigen::Index n, double p) {
  if (n == 0) return TrialRow::nan;
  const double pos = p * static_cast<double>(n - 1);
  const auto lo = static_cast<Eigen::Index>(std::floor(pos));
  const Eigen::Index hi = std::min(lo + 1, n - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

Outcome outcome_of(Status s) {
  switch (s) {
    case Status::converged: return Outcome::converged;
    case Status::max_iterations: return Outcome::max_iterations;
    case Status::feature_lost: return Outcome::feature_lost;
    case Status::diverged: return Outcome::diverged;
    case Status::interrupted: return Outcome::interrupted;
    case Status::running: break;
  }
  return Outcome::error;
}

}  // namespace

void DepthMetrics::add(int k, double mean_error_pct, const VecX& zhat, const VecX& z, const VecX& zstd) {
  last_k_ = k;
  last_error_ = mean_error_pct;
  for (int j = 0; j < 2; ++j)
    if (!(mean_error_pct < kThresholds[j])) last_above_[j] = k;  // NaN counts as not below
  for (Eigen::Index i = 0; i < zhat.size(); ++i) {
    if (!(std::isfinite(zstd[i]) && zstd[i] > 0)) continue;
    const double r = (zhat[i] - z[i]) / zstd[i];
    nees_sum_ += r * r;
    ++nees_n_;
  }
}

std::optional<int> DepthMetrics::settle(double pct) const {
  const int j = pct == kThresholds[0] ? 0 : 1;
  assert(pct == kThresholds[j]);
  if (last_k_ < 0 || !(last_error_ < pct)) return std::nullopt;
  return last_above_[j] + 1;
}

void RowObserver::row(const Trial& t) {
  const Workspace& w = t.workspace();
  const double mean = t.last_row().depth_error_pct.first;
  sum_mean_ += mean;
  metrics_.add(t.k(), mean, w.zhat, w.z, w.zstd);
  if (rows_++ == 0) first_px_ = t.error_norm_px();
  if (next_) next_->row(t);
}

std::pair<double, double> RowObserver::point_percentiles(const VecX& depth_err) {
  if (rows_ == 0) return {TrialRow::nan, TrialRow::nan};
  sorted_ = depth_err;
  std::sort(sorted_.data(), sorted_.data() + sorted_.size());
  return {sorted_quantile(sorted_.data(), sorted_.size(), 0.5), sorted_quantile(sorted_.data(), sorted_.size(), 0.9)};
}

TrialRow run_one(const Config& c, TrialWorker& w, std::uint64_t k, TraceSink* trace, const std::atomic<bool>* stop) {
  TrialRow row;
  row.trial = k;
  row.seed = c.seed;
  try {
    const DrawnSetup d = draw_trial_setup(c, k);
    row.redraws = d.redraws;
    if (!d.ok) {
      row.reason = d.reason;
      return row;
    }
    w.obs.start(trace);
    const TrialResult r = run_trial(c, w.ws, d.setup, &w.obs, stop);
    row.outcome = outcome_of(r.status);
    row.reason = r.reason;
    row.iterations = r.iterations;
    row.rows = r.rows;
    row.path_length = r.path_length;
    row.hidden_point_frames = r.hidden_point_frames;
    row.blind_rows = r.blind_rows;
    if (r.rows > 0) {
      row.final_error_norm = r.final_error_norm;
      row.final_error_norm_px = r.final_error_norm_px;
      row.depth_error_pct_mean = r.depth_error_pct_mean;
      row.depth_error_pct_max = r.depth_error_pct_max;
      std::tie(row.depth_error_pct_median, row.depth_error_pct_p90) = w.obs.point_percentiles(w.ws.depth_err);
      row.depth_error_pct_time_mean = w.obs.time_mean();
      row.initial_error_norm_px = w.obs.first_error_norm_px();
      row.final_true_error_norm_px = r.final_true_error_norm_px;
      row.depth_settle_5pct = w.obs.metrics().settle(5.0);
      row.depth_settle_1pct = w.obs.metrics().settle(1.0);
      row.nees_mean = w.obs.metrics().nees_mean();
    }
    if (row.outcome == Outcome::converged) row.time_to_converge = r.iterations * c.control.dt;
    // A non-finite summary value is a divergence the loop did not catch.
    const bool finite = r.rows == 0 || (std::isfinite(row.final_error_norm) && std::isfinite(row.depth_error_pct_max) &&
                                        std::isfinite(row.path_length));
    if (!finite && row.outcome != Outcome::diverged) {
      row.outcome = Outcome::diverged;
      row.reason = fmt::format("non-finite result after {} iterations", r.iterations);
    }
  } catch (const std::exception& e) {
    row.outcome = Outcome::error;
    row.reason = e.what();
  } catch (...) {
    row.outcome = Outcome::error;
    row.reason = "unknown exception";
  }
  return row;
}

EngineResult run_jobs(std::span<const Config* const> cells, const JobList& jobs, const EngineOptions& o,
                      const std::function<void(std::size_t, const TrialRow&)>& on_row) {
  const std::size_t n = jobs.size();
  int threads = platform::thread_count(o.threads);
  threads = static_cast<int>(std::clamp<std::size_t>(n, 1, static_cast<std::size_t>(std::max(threads, 1))));
  const std::size_t window = o.window ? o.window : 256 * static_cast<std::size_t>(threads);

  std::atomic<std::size_t> next_job{0};
  std::atomic<bool> abort{false};  // on_row failed: dispense nothing more
  std::mutex m;
  std::condition_variable room;
  ReorderBuffer<TrialRow> buffer;
  std::exception_ptr failure;
  auto stopped = [&] { return abort.load() || (o.stop && o.stop->load()); };
  // The first failure ends the run: nothing more is dispensed, waiting threads wake up.
  auto stop_with = [&](std::exception_ptr e) {
    {
      std::lock_guard lock(m);
      if (!failure) failure = std::move(e);
      abort.store(true);
    }
    room.notify_all();
  };

#pragma omp parallel num_threads(threads)
  {
    std::vector<std::unique_ptr<TrialWorker>> workers(cells.size());
    std::size_t last_cell = workers.size();
    while (!stopped()) {
      const std::size_t i = next_job.fetch_add(1);
      if (i >= n) break;
      {
        // Bounded reorder buffer: wait while this job is too far ahead of the
        // oldest unfinished one (that one is running on another thread).
        std::unique_lock lock(m);
        room.wait(lock, [&] { return i < buffer.next() + window || abort.load(); });
      }
      const Job job = jobs.at(i);
      // Keep one workspace per thread: a thread moving on to another cell frees
      // the last one (cell-major lists never return to it).
      if (last_cell != job.cell && last_cell < workers.size()) workers[last_cell].reset();
      last_cell = job.cell;
      TrialRow row;
      try {
        auto& w = workers[job.cell];
        if (!w) w = std::make_unique<TrialWorker>(*cells[job.cell]);
        std::optional<io::AtomicFile> file;
        std::optional<io::TraceCsvWriter> writer;
        if (o.trace_name) {
          file.emplace(o.trace_dir, o.trace_name(job), o.overwrite_traces);
          writer.emplace(*file, w->ws);
        }
        row = run_one(*cells[job.cell], *w, job.trial, writer ? &*writer : nullptr, o.hard_stop);
        if (file) file->commit();
      } catch (const io::WriteError&) {  // a trace that cannot be written stops the run: its rows so far are kept
        stop_with(std::current_exception());
        continue;
      } catch (const io::OutputError&) {  // a trace's name taken by something not of this run
        const std::string name = o.trace_name(job);
        const std::string what = io::entry_type(o.trace_dir, name);
        stop_with(std::make_exception_ptr(io::WriteError(fmt::format(
            "cannot write {}: a {} that is not of this run is in the way of trial {}'s trace; move it away",
            (o.trace_dir / name).string(), what.empty() ? "file" : what, job.trial))));
        continue;
      } catch (const std::exception& e) {  // the workspace
        row = TrialRow{};
        row.trial = job.trial;
        row.seed = cells[job.cell]->seed;
        row.reason = e.what();
      }
      row.cell = job.cell;
      {
        std::lock_guard lock(m);
        if (!failure) {
          try {
            buffer.put(i, std::move(row), on_row);
          } catch (...) {
            failure = std::current_exception();
            abort.store(true);
          }
        }
      }
      room.notify_all();
    }
  }
  if (failure) std::rethrow_exception(failure);
  return {std::min(next_job.load(), n), threads};
}

}  // namespace ibvs::experiment
