#pragma once
// What trials.csv holds about one trial: produced by run_one() from (config,
// trial index) alone, so any subset of trials can be run anywhere, in any
// order, and its rows merged.
//
// for_each_field() below is the one declaration of a row: the CSV header,
// writer and reader (experiment/records/trials_csv) and the MPI packing all walk it, so a new
// column is one member and one line here (plus whatever computes its value).
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

namespace ibvs::experiment {

/// The status column: the trial's own Status, or error (it threw, or no possible start).
enum class Outcome { converged, max_iterations, feature_lost, diverged, error, interrupted };
inline constexpr int kOutcomes = 6;
std::string_view to_string(Outcome o);

struct TrialRow {
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  std::uint32_t cell = 0;  // sweep cell (0 for mc)
  std::uint64_t trial = 0;
  std::uint64_t seed = 0;
  Outcome outcome = Outcome::error;
  int iterations = 0;  // camera motions before the last row
  int rows = 0;        // trace rows (0: the trial never produced one)
  double final_error_norm = nan, final_error_norm_px = nan;
  double depth_error_pct_mean = nan, depth_error_pct_max = nan;      // over the points, last row
  double depth_error_pct_median = nan, depth_error_pct_p90 = nan;    // over the points, last row
  double depth_error_pct_time_mean = nan;  // the per-row mean over the points, averaged over the rows
  double initial_error_norm_px = nan;      // first row
  double time_to_converge = nan;           // s, converged trials only
  double path_length = nan;                // m, camera translation travelled
  std::optional<int> depth_settle_5pct, depth_settle_1pct;  // DepthMetrics::settle; none: never settled
  double nees_mean = nan;                  // DepthMetrics::nees_mean
  double final_true_error_norm_px = nan;   // last row, without pixel noise
  int redraws = 0;
  std::string reason;
  long long hidden_point_frames = 0;  // /occlusion: (point, row) pairs hidden
  int blind_rows = 0;                 // /occlusion: rows with fewer than 3 points seen
};

/// Which studies write a column: all of them, sweeps only (the cell index), or
/// studies with /occlusion in some cell (its counters).
enum class Scope { all, sweep, occlusion };

/// The optional column groups of one trials.csv.
struct Columns {
  bool cell = false;       // a sweep: the cell index
  bool occlusion = false;  // some cell hides points: hidden_point_frames, blind_rows
  Columns(bool with_cell = false, bool with_occlusion = false) : cell(with_cell), occlusion(with_occlusion) {}
  bool wanted(Scope s) const { return s == Scope::all || (s == Scope::sweep ? cell : occlusion); }
};

/// The iterations column: written only for a trial that produced a trace row,
/// so it carries the row count with it (readers know only "some rows": 1).
template <class Int>
struct IterationsField {
  Int& iterations;
  Int& rows;
};

/// Calls v(name, member, scope) for every column of trials.csv, in column
/// order. Row is TrialRow or const TrialRow; members come as (const) references.
template <class Row, class V>
void for_each_field(Row& r, V&& v) {
  static_assert(std::is_same_v<std::remove_const_t<Row>, TrialRow>);
  using Int = std::conditional_t<std::is_const_v<Row>, const int, int>;
  constexpr Scope all = Scope::all;
  v("trial", r.trial, all);  // the spec's columns first
  v("seed", r.seed, all);
  v("status", r.outcome, all);
  v("iterations", IterationsField<Int>{r.iterations, r.rows}, all);
  v("final_error_norm", r.final_error_norm, all);
  v("final_error_norm_px", r.final_error_norm_px, all);
  v("depth_error_pct_mean", r.depth_error_pct_mean, all);
  v("depth_error_pct_max", r.depth_error_pct_max, all);
  v("depth_error_pct_median", r.depth_error_pct_median, all);  // then ibvs's own
  v("depth_error_pct_p90", r.depth_error_pct_p90, all);
  v("depth_error_pct_time_mean", r.depth_error_pct_time_mean, all);
  v("initial_error_norm_px", r.initial_error_norm_px, all);
  v("time_to_converge", r.time_to_converge, all);
  v("path_length", r.path_length, all);
  v("depth_settle_5pct", r.depth_settle_5pct, all);
  v("depth_settle_1pct", r.depth_settle_1pct, all);
  v("nees_mean", r.nees_mean, all);
  v("final_true_error_norm_px", r.final_true_error_norm_px, all);
  v("redraws", r.redraws, all);
  v("reason", r.reason, all);
  v("cell", r.cell, Scope::sweep);
  v("hidden_point_frames", r.hidden_point_frames, Scope::occlusion);
  v("blind_rows", r.blind_rows, Scope::occlusion);
}

}  // namespace ibvs::experiment
