#pragma once
// The journal beside the rows of a run in progress (trials.csv.tmp.PID.journal):
// after each row, the row count and the first 64 bits of the SHA-256 of the
// rows file up to that row. It is written only after the rows it covers were
// written to the rows file, so it never vouches for a row the file does not
// hold (after a crash of the machine, rows lost with the page cache are
// missing, or fail their digest: never passed on). A
// resume keeps the rows the journal covers (an edited one is refused, naming
// it) and runs the rest again: a killed run can never pass on a row that no
// run computed.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "ibvs/io/dir.hpp"
#include "ibvs/io/sha256.hpp"

namespace ibvs::experiment {

inline constexpr const char* kJournalFormat = "ibvs-rows-journal/1";

class JournalWriter {
 public:
  /// Creates DIR/<rows_file>.journal (never over an existing file or a link);
  /// throws io::WriteError.
  JournalWriter(const io::Dir& dir, const std::string& rows_file);
  /// Removes the journal when its rows file is gone (nothing written, or committed).
  ~JournalWriter();
  JournalWriter(const JournalWriter&) = delete;
  JournalWriter& operator=(const JournalWriter&) = delete;
  /// Notes a row written: `rows` so far and the digest of the file up to it.
  void add(std::uint64_t rows, const io::Sha256& digest);
  /// Writes what add() noted: call only once the rows it covers were written
  /// to the rows file (flushed to the OS). Throws io::WriteError.
  void flush();
  /// Rows the journal on disk vouches for.
  std::uint64_t vouched() const { return vouched_; }

 private:
  io::Dir dir_;
  std::string rows_file_, name_, pending_;
  std::uint64_t noted_ = 0, vouched_ = 0;
  std::FILE* f_ = nullptr;
};

/// A journal read back: the digest prefix after each row it covers.
class JournalReader {
 public:
  /// Reads DIR/<rows_file>.journal; nullopt when there is none. Throws
  /// io::OutputError when it is not a journal (a partial last line is dropped).
  static std::optional<JournalReader> open(const std::filesystem::path& rows_path);
  std::uint64_t rows() const { return digests_.size(); }
  /// The digest prefix recorded after row i (0-based).
  const std::string& after(std::uint64_t i) const { return digests_[i]; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::vector<std::string> digests_;
};

/// The journal's digest prefix of a running digest.
std::string journal_digest(const io::Sha256& d);

}  // namespace ibvs::experiment
