#pragma once
// Rows already on disk (an interrupted run, a killed rank, the shards of a
// job array) read back into TrialRows, and engines that hand them on in
// place of running them: resume (run only what is missing) and merge (run
// nothing). Together with run_one()'s "(config, k) alone" this is what makes a
// resumed or merged folder byte-identical to an uninterrupted run.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ibvs/experiment/engines/engine.hpp"
#include "ibvs/experiment/records/journal.hpp"
#include "ibvs/experiment/records/manifest.hpp"
#include "ibvs/experiment/records/stats.hpp"
#include "ibvs/experiment/engines/stream.hpp"
#include "ibvs/io/csv.hpp"

namespace ibvs::experiment {

/// Reads trials.csv one whole row at a time. A row is whole when it ends in
/// '\n' outside quotes; an unterminated last row (the writer was killed) is
/// dropped. Every row must read back to exactly its own text, so a row passed
/// on is written again byte for byte. The rows of a killed run
/// (trials.csv.tmp.PID) are read only as far as their journal vouches for
/// them (records/journal.hpp): an edited row is refused, naming it, and the
/// rows after the journal's last entry are left for the resume to run again.
class TrialsReader {
 public:
  /// Throws io::OutputError when the file cannot be read (or is not a regular
  /// file), its header is not trials.csv's (with the cell column when sweep),
  /// or it is a killed run's rows file without a journal.
  TrialsReader(std::filesystem::path path, bool sweep);
  /// The next whole row into `row`; false at the end of the whole rows.
  bool next(TrialRow& row);
  const std::filesystem::path& path() const { return path_; }
  std::uint64_t line() const { return line_; }   // of the row last returned (header: 1)
  bool dropped_partial() const { return partial_; }
  /// Whole rows past the journal's last entry (not read: run again).
  std::uint64_t unvouched() const { return unvouched_; }

 private:
  bool record(std::string& text);
  std::filesystem::path path_;
  io::InputFile in_;
  std::optional<JournalReader> journal_;
  io::Sha256 digest_;
  std::uint64_t rows_ = 0, unvouched_ = 0;
  std::string part_;
  bool sweep_, partial_ = false;
  experiment::Columns cols_;  // from the header: the cell column (sweep), the occlusion counters
  std::uint64_t line_ = 1, next_line_ = 1;  // the header is line 1
  std::string text_;
  std::vector<std::string> fields_;
  io::CsvRow check_;
};

/// The rows of a Plan's jobs found in some trials.csv files, each in output
/// order. Rows with status interrupted count as missing (they have no verdict).
class ExistingRows {
 public:
  /// duplicates_fatal: a job found twice is an error (merge); otherwise the
  /// first copy is kept (resume: an older trials.csv beside a newer .tmp).
  /// Throws io::OutputError for a row that is not a job of the plan, or out of order.
  ExistingRows(const Plan& plan, std::vector<std::filesystem::path> files, bool sweep, bool duplicates_fatal);
  std::uint64_t present() const { return present_; }
  std::uint64_t missing() const { return plan_.size() - present_; }
  std::uint64_t dropped_partial() const { return dropped_; }
  /// Rows of killed runs past their journal's last entry (run again).
  std::uint64_t unvouched() const { return unvouched_; }
  bool has(std::uint64_t local) const { return have_[local]; }
  /// Whole rows found in each file (in the order given).
  const std::vector<std::uint64_t>& rows_per_file() const { return per_file_; }
  /// The jobs without a row, in output order.
  JobList missing_jobs() const;
  /// Hands on every present row with local position < limit not handed on yet,
  /// in order, as emit(local, row). Call with increasing limits.
  void emit_until(std::uint64_t limit, const RowFn& emit);

 private:
  struct Cursor {
    std::unique_ptr<TrialsReader> reader;
    TrialRow row;
    std::uint64_t local = 0;
    bool ok = false;
  };
  void advance(Cursor& c);
  const Plan& plan_;
  std::vector<std::filesystem::path> files_;
  bool sweep_;
  std::vector<bool> have_;
  std::vector<std::uint64_t> per_file_;
  std::uint64_t present_ = 0, dropped_ = 0, unvouched_ = 0, emitted_to_ = 0;
  std::vector<Cursor> cursors_;
};

/// Runs only the jobs `rows` lacks, on `inner`, and hands every row of the
/// plan on in order (the rows found and the new ones interleaved). The job
/// list it is given must be plan.jobs().
Engine resume_engine(const Plan& plan, ExistingRows& rows, Engine inner);
/// Runs nothing: hands on the rows found; throws when any job lacks a row.
Engine replay_engine(const Plan& plan, ExistingRows& rows);
/// run_jobs as an Engine.
Engine local_engine();

/// The folder (o.folder) is taken and claimed by the caller (result_folder.hpp);
/// traces are named as an unsharded run names them.
using ShardRunOptions = RunOptions;
using ShardRunResult = RunTally;

/// One shard of a run into o.folder: trials.csv holding the shard's rows in
/// output order (same header and row format as an unsharded run) and
/// manifest.json (written first, and again with the rows' digest at the end).
/// A write that fails throws io::WriteError saying how to finish.
ShardRunResult run_shard(const std::vector<const Config*>& cells, bool sweep, const Plan& plan, const Manifest& m,
                         const ShardRunOptions& o, const Engine& engine);

}  // namespace ibvs::experiment
