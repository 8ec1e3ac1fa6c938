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
#include <optional>
#include <string_view>
#include <vector>

#include "ibvs/io/dir.hpp"

namespace ibvs::experiment {

/// The program as the user invoked it (main's argv[0]), for the commands that
/// messages suggest; "ibvs" until set.
void set_command_name(std::string name);
const std::string& command_name();
/// s as one POSIX shell word: as is when it is plain, else single-quoted.
std::string shell_word(const std::string& s);

/// The lock file in a result folder (flock'ed, holds the holder's pid).
inline constexpr const char* kLockName = ".ibvs.lock";

/// The final names ibvs writes at the top of a result folder (trials.csv, ...).
bool is_result_name(const std::string& name);
/// "NAME.tmp.PID" or "NAME.tmp.PID.N" (digits only) of a result name or of
/// `base`: the temporaries AtomicFile makes; the final name, else empty.
std::string temp_base(const std::string& name);
/// The journal beside a rows temporary: "trials.csv.tmp.PID.journal".
std::string journal_name(const std::string& rows_file);
/// The trace of a job in DIR/traces: trial_NNNNN.csv, in a sweep cell_CCC_trial_NNNNN.csv.
std::string trace_name(std::uint32_t cell, std::uint64_t trial, bool sweep);

/// DIR-2, DIR-3, ...: the first that does not exist (what a refusal suggests instead).
std::filesystem::path free_sibling(const std::filesystem::path& dir);

/// The pid holding DIR's lock, when a live process holds it.
std::optional<std::string> live_holder(const std::filesystem::path& dir);

class ResultFolder {
 public:
  /// Makes DIR (and its parents) when missing and takes it for this object's
  /// life: an exclusive flock on DIR/.ibvs.lock, which holds our pid. Throws
  /// io::OutputError when DIR cannot be made or written, when another run
  /// holds it (naming that run's pid), when DIR lies inside a folder another
  /// run holds, when DIR is not empty and holds nothing of ibvs's (a home
  /// folder, '/'), or when its lock is a symbolic link. read_only: a folder
  /// only read (the source of --resume DIR --out OTHER): not made, and read
  /// unlocked when the lock file cannot be made there (a full disk, a
  /// read-only mount).
  explicit ResultFolder(std::filesystem::path dir, bool read_only = false);
  /// Releases the lock and removes the lock file.
  ~ResultFolder();
  ResultFolder(const ResultFolder&) = delete;
  ResultFolder& operator=(const ResultFolder&) = delete;

  const std::filesystem::path& dir() const { return dir_; }
  /// The open folder: every file in it is opened relative to it (io/dir.hpp).
  const io::Dir& handle() const { return handle_; }
  /// DIR/traces, made when missing; a link or a file there is an io::OutputError.
  io::Dir traces() const { return handle_.sub("traces", true); }
  std::filesystem::path operator/(const std::string& name) const { return dir_ / name; }

  /// Before a new result into DIR. Refuses (io::OutputError) when DIR holds
  /// rows of an unfinished run (the message names its --resume command), an
  /// earlier result, a temporary that is not empty, or something other than
  /// a file under a name of ours (e.g. trace.csv a folder, traces/ a link);
  /// with force, removes every file ibvs owns there and nothing else. The
  /// owned names are exact: the result names, the traces of the jobs the
  /// folder's manifest plans (trial_NNNNN.csv, cell_CCC_trial_NNNNN.csv), and
  /// their temporaries NAME.tmp.PID; nothing matched by pattern. Empty
  /// temporaries of ours (a failed write) are removed either way.
  void claim(bool force);
  /// Before finishing an unfinished run in DIR: keeps its rows and results;
  /// removes the partial traces of its killed trials (NAME.tmp.PID of a
  /// planned trace), which the resume writes again.
  void claim_for_resume(std::string kind);
  /// "monte_carlo" or "sweep": what the run writing into DIR is (for resume_command()).
  void set_kind(std::string kind) { kind_ = std::move(kind); }

  /// trials.csv (when present) and the temporaries trials.csv.tmp.PID a killed
  /// run leaves, in that order.
  std::vector<std::filesystem::path> row_files() const;
  /// After a resume in place has committed trials.csv: removes the other row
  /// files and their journals.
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
  /// What DIR/traces is ("" when absent, "folder"); a link or a file there is an io::OutputError.
  std::string checked_traces_type() const;
  std::filesystem::path dir_;
  io::Dir handle_;
  int fd_ = -1;
  std::string kind_;
};

/// Whole data rows (lines after the header) in a rows file; 0 when it cannot be read.
std::uint64_t count_rows(const std::filesystem::path& file);

}  // namespace ibvs::experiment
