#pragma once
// A Monte Carlo run or a sweep into an output folder: trials.csv written in
// trial order while the run goes on, then summary.json (and sweep.csv).
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "ibvs/scenario/config.hpp"
#include "ibvs/experiment/engines/engine.hpp"
#include "ibvs/experiment/records/manifest.hpp"
#include "ibvs/experiment/records/stats.hpp"
#include "ibvs/experiment/engines/stream.hpp"

namespace ibvs::experiment {

/// One cell of a sweep: its config and the value of each axis.
struct Cell {
  Config cfg;
  std::vector<nlohmann::json> values;
};

/// The cells of base's sweep, the first axis varying slowest: base's resolved
/// JSON without /sweep, each axis applied as --set KEY=VALUE, then parsed.
/// Throws ConfigError naming the cell when a combination is not a valid config:
/// every problem of the first max_failing failing cells (in cell order), then
/// one line counting the other failing cells.
std::vector<Cell> expand_sweep(const Config& base, std::size_t max_failing = SIZE_MAX);
/// "noise.pixel_sigma=0.5, estimator.type=gpf"
std::string describe_cell(const std::vector<SweepAxis>& axes, const std::vector<nlohmann::json>& values);

struct StudyOptions : RunOptions {
  /// Runs the jobs in place of run_jobs (MPI ranks, resume, merge: see resume.hpp); empty: run_jobs.
  Engine engine;
  /// Written to DIR/manifest.json before the first trial, and again with the
  /// digest of the rows once trials.csv is committed. Empty: make_manifest of the run.
  std::optional<Manifest> manifest;
  /// Recorded in summary.json as "ibvs_version" and "command_line" (the only
  /// fields, with the timing ones, in which a resumed or merged summary differs).
  std::string ibvs_version, command_line;
};

struct StudyResult : RunTally {
  std::vector<std::uint64_t> requested;  // trials per cell
  std::vector<std::filesystem::path> written;
};

/// `ibvs mc`: DIR/manifest.json, DIR/trials.csv and DIR/summary.json into
/// o.folder (locked and claimed by the caller; when null, o.out is taken and
/// claimed here with o.force: io::OutputError before anything ran). A write
/// that fails throws io::WriteError saying what is kept and how to finish.
StudyResult run_monte_carlo(const Config& c, const StudyOptions& o);
/// `ibvs sweep`: DIR/trials.csv (with a cell column), DIR/sweep.csv, DIR/summary.json;
/// all trials of all cells share one pool of threads.
StudyResult run_sweep(const Config& base, const std::vector<Cell>& cells, const StudyOptions& o);

/// Runs write() (a file committed after the rows), adding to an io::WriteError
/// that the rows are kept and the command that finishes the run.
void write_committed(const ResultFolder& folder, const std::function<void()>& write, std::uint64_t rows);

}  // namespace ibvs::experiment
