#pragma once
// The one owner of a result folder (run, mc, sweep, shard, resume, merge):
// whether the folder is free (an exclusive lock for the whole run), whether
// it holds earlier results (refused, or with --force the whole set of files
// ibvs writes is removed and nothing else), whether it holds the rows of an
// unfinished run (never removed without --force; the message names the
// --resume command), and how files are committed (a temporary beside the
// final name, renamed into place; rows are never deleted on failure). The
// rules are documented in docs/results.md.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace ibvs::experiment {

/// The program as the user invoked it (main's argv[0]), for the commands that
/// messages suggest; "ibvs" until set.
void set_command_name(std::string name);
const std::string& command_name();
/// s as one POSIX shell word: as is when it is plain, else single-quoted.
std::string shell_word(const std::string& s);

/// The lock file in a result folder (flock'ed, holds the holder's pid).
inline constexpr const char* kLockName = ".ibvs.lock";

/// Names ibvs writes in a result folder: the final files, the traces folder's files.
bool is_result_name(const std::string& name);
bool is_trace_name(const std::string& name);

class ResultFolder {
 public:
  /// Makes DIR (and its parents) when missing and takes it for this object's
  /// life: an exclusive flock on DIR/.ibvs.lock, which holds our pid. Throws
  /// io::OutputError when DIR cannot be made or written, or when another run
  /// holds it (naming that run's pid). read_only: a folder only read (the
  /// source of --resume DIR --out OTHER): not made, and read unlocked when
  /// the lock file cannot be made there (a full disk, a read-only mount).
  explicit ResultFolder(std::filesystem::path dir, bool read_only = false);
  /// Releases the lock and removes the lock file.
  ~ResultFolder();
  ResultFolder(const ResultFolder&) = delete;
  ResultFolder& operator=(const ResultFolder&) = delete;

  const std::filesystem::path& dir() const { return dir_; }
  std::filesystem::path operator/(const std::string& name) const { return dir_ / name; }

  /// Before a new result into DIR. Refuses (io::OutputError) when DIR holds
  /// rows of an unfinished run (the message names its --resume command), an
  /// earlier result, or something other than a file under a name of ours
  /// (e.g. trace.csv a folder); with force, removes every file ibvs writes
  /// (results, traces, rows, temporaries) and nothing else. Empty leftovers
  /// of ours (a temporary of a failed write) are removed either way.
  void claim(bool force);
  /// Before finishing an unfinished run in DIR: keeps everything.
  void claim_for_resume(std::string kind) { kind_ = std::move(kind); }
  /// "monte_carlo" or "sweep": what the run writing into DIR is (for resume_command()).
  void set_kind(std::string kind) { kind_ = std::move(kind); }

  /// trials.csv (when present) and the temporaries trials.csv.tmp.* a killed
  /// run leaves, in that order.
  std::vector<std::filesystem::path> row_files() const;
  /// After a resume in place has committed trials.csv: removes the other row files.
  void remove_stale_rows() const;

  /// The command that finishes the run writing into DIR, e.g.
  /// "ibvs mc --resume results/x"; empty when DIR holds no study.
  std::string resume_command() const;
  /// What a failed write says beyond the error: what is kept and the command that finishes the run.
  std::string finish_hint(std::uint64_t rows_kept, const std::filesystem::path& rows_file) const;

  /// Writes DIR/name whole (temporary file, then rename): throws
  /// io::WriteError, no temporary left.
  void write_file(const std::string& name, std::string_view text) const;

 private:
  std::filesystem::path dir_;
  int fd_ = -1;
  std::string kind_;
};

/// Whole data rows (lines after the header) in a rows file.
std::uint64_t count_rows(const std::filesystem::path& file);

}  // namespace ibvs::experiment
