#pragma once
// An output file written under a temporary name beside its final one and
// renamed into place by commit(), so a reader never sees half a file and an
// existing result is never replaced unless overwrite was asked for. Which
// files a result folder holds, and when they may be replaced, is decided by
// io::ResultFolder (result_folder.hpp); this is only how one file is written.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "ibvs/io/dir.hpp"

namespace ibvs::io {

/// An output problem found before anything ran (an existing result, a folder
/// in use or unwritable): the user can fix it; exit status 2.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file could not be written after the run started (ENOSPC, EACCES, EIO):
/// the run did not finish as asked; exit status 1. The message says what was
/// kept and how to finish.
class WriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class AtomicFile {
 public:
  /// Throws OutputError when `path` exists and !overwrite, WriteError when the
  /// temporary file cannot be created.
  AtomicFile(std::filesystem::path path, bool overwrite);
  /// The file `name` in `dir`: the temporary is made and renamed relative to
  /// the folder's descriptor, never through a symbolic link.
  AtomicFile(const Dir& dir, const std::string& name, bool overwrite);
  /// Without commit(): removes the temporary file, unless keep_on_failure()
  /// was called and more than its prefix was written (rows a resume can use).
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Throws WriteError.
  void write(std::string_view s);
  /// Pushes what was written to the OS (the temporary file stays readable); throws WriteError.
  void flush();
  /// Flushes and syncs the temporary file (its bytes are then on disk); throws WriteError.
  void sync();
  /// Flushes, syncs, closes and renames the temporary file to the final path;
  /// throws WriteError (the temporary is then removed unless kept, see above).
  void commit();
  /// A file of rows: never deleted on failure once it holds more than its
  /// first `prefix` bytes (the header).
  void keep_on_failure(std::uint64_t prefix) { keep_ = true, prefix_ = prefix; }
  std::uint64_t bytes_written() const { return written_; }
  const std::filesystem::path& path() const { return path_; }
  const std::filesystem::path& temp_path() const { return tmp_; }

 private:
  void create(bool overwrite);
  void discard();
  Dir dir_;
  std::string name_, tmp_name_;
  std::filesystem::path path_, tmp_;
  std::FILE* f_ = nullptr;
  bool overwrite_;
  bool keep_ = false, committed_ = false;
  std::uint64_t prefix_ = 0, written_ = 0;
};

/// Makes the folder (and parents); throws OutputError when it cannot (naming
/// a dangling symbolic link or a file in the way as such).
void ensure_directory(const std::filesystem::path& dir);

}  // namespace ibvs::io
