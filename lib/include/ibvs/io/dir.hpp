#pragma once
// Files of a result folder are opened relative to the folder's descriptor
// (openat), and never through a symbolic link, so a link planted inside a
// result folder (traces/ -> elsewhere, .ibvs.lock -> a file of the user's)
// cannot redirect a write. Files read back (rows, manifests, traces) are
// opened only when they are regular files, without blocking: a FIFO, a
// device or a link to one is refused at once, and lines are read with a
// bound on their length.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

namespace ibvs::io {

/// An open folder (shared between copies).
class Dir {
 public:
  Dir() = default;
  /// Opens `path`, a folder the user named (a link there is followed: it is
  /// the user's choice of folder); throws OutputError.
  static Dir open(const std::filesystem::path& path);
  /// The folder `name` inside this one, made when missing (create); throws
  /// OutputError when it is a symbolic link, not a folder, or cannot be made.
  Dir sub(const std::string& name, bool create) const;
  bool is_open() const { return fd_ != nullptr; }
  int fd() const { return fd_ ? *fd_ : -1; }
  /// The path it was opened as, for messages.
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::shared_ptr<const int> fd_;
  std::filesystem::path path_;
};

/// What is at `name` in `dir` without following a link: "file", "folder",
/// "symbolic link", "FIFO", "device", "socket", or "" when nothing is.
std::string entry_type(const Dir& dir, const std::string& name);
std::string entry_type(const std::filesystem::path& path);

/// A regular file opened for reading, relative to `dir` (or by path), never
/// through a link and never blocking; throws OutputError naming what is there
/// instead ("... is a FIFO, not a regular file").
class InputFile {
 public:
  InputFile(const Dir& dir, const std::string& name);
  explicit InputFile(const std::filesystem::path& path);
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;
  /// Up to n bytes into buf; 0 at the end. Throws OutputError on a read error.
  std::size_t read(char* buf, std::size_t n);
  /// The next line without its '\n' into `line`: false at the end of the
  /// file; `terminated` is false for a last line without '\n'. A line longer
  /// than max_line bytes is an OutputError naming the file and the line.
  bool line(std::string& line, bool& terminated, std::size_t max_line);
  std::uint64_t size() const { return size_; }  // when opened
  const std::filesystem::path& path() const { return path_; }

 private:
  void open_checked(int dirfd, const std::string& name);
  int fd_ = -1;
  std::filesystem::path path_;
  std::uint64_t size_ = 0, lines_ = 0;
  std::unique_ptr<char[]> buf_;
  std::size_t pos_ = 0, end_ = 0;
  bool eof_ = false;
};

/// A record of the result files (trials.csv, a trace) is at most this long:
/// a trials.csv row is a few hundred bytes.
inline constexpr std::size_t kMaxRecordBytes = std::size_t(1) << 20;

}  // namespace ibvs::io
