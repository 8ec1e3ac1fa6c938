#pragma once
// Running jobs through an engine and streaming their rows, in output order,
// into an open trials.csv: what a whole run (study.hpp) and one shard
// (resume.hpp) have in common.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <vector>

#include "ibvs/experiment/engines/engine.hpp"
#include "ibvs/experiment/records/result_folder.hpp"
#include "ibvs/experiment/records/stats.hpp"

namespace ibvs::experiment {

struct RunTally;

struct RunOptions {
  std::filesystem::path out;
  /// The folder out names, taken (locked and claimed) by the caller: see result_folder.hpp.
  ResultFolder* folder = nullptr;
  bool force = false;   // replace existing results
  bool traces = false;  // also DIR/traces/trial_NNNNN.csv (cell_CCC_trial_NNNNN.csv in a sweep)
  int threads = 0;      // 0: OpenMP's default
  const std::atomic<bool>* stop = nullptr;
  const std::atomic<bool>* hard_stop = nullptr;
  /// Called after each row is written (in output order): done, total, successes.
  std::function<void(std::uint64_t, std::uint64_t, std::uint64_t)> progress;
  /// Called with the tally (rows_sha256 set) once every row is on disk and
  /// before trials.csv takes its final name: the manifest records the digest
  /// first, so a committed trials.csv always has one. Throws io::WriteError.
  std::function<void(const RunTally&)> before_commit;
  /// Resuming: traces of planned trials that are there already are replaced
  /// (a killed run's trace of a trial whose row it never wrote).
  bool resuming = false;
};

/// What the rows of a run add up to.
struct RunTally {
  std::vector<CellStats> cells;
  std::uint64_t total = 0, done = 0, successes = 0;
  bool partial = false;  // stopped before every trial had its verdict
  double wall_s = 0;
  int threads = 1;
  std::uint64_t errors = 0;       // rows with status error (the trial could not run)
  std::string first_error;        // the reason of the first of them
  std::string rows_sha256;        // of trials.csv as committed (io/sha256.hpp)
};

/// Runs `jobs` with `engine` into o.folder's trials.csv: the header, then each
/// row as it comes into a temporary file, tallied into res (cells sized and
/// total set by the caller). About once a second the rows are synced and the
/// journal (records/journal.hpp) records the digest after each of them, so a
/// killed run leaves rows a resume can trust; the rows file is never deleted
/// on failure once it holds a row. At the end sets partial, wall_s, threads
/// and rows_sha256, calls o.before_commit and commits the file. A write that
/// fails (a row, a trace, the journal) throws io::WriteError saying how many
/// rows are kept where, and the command that finishes the run. Returns the
/// path written.
std::filesystem::path stream_rows(const Engine& engine, std::span<const Config* const> cells, const JobList& jobs,
                                  const RunOptions& o, bool sweep, RunTally& res);

}  // namespace ibvs::experiment
