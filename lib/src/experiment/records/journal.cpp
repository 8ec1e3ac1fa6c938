#include "ibvs/experiment/records/journal.hpp"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include "ibvs/experiment/records/result_folder.hpp"
#include "ibvs/io/atomic_file.hpp"

namespace ibvs::experiment {

namespace fs = std::filesystem;

std::string journal_digest(const io::Sha256& d) { return d.hex().substr(0, 16); }

JournalWriter::JournalWriter(const io::Dir& dir, const std::string& rows_file)
    : dir_(dir), rows_file_(rows_file), name_(journal_name(rows_file)) {
  const int fd = ::openat(dir_.fd(), name_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) throw io::WriteError(fmt::format("cannot write {}: {}", (dir_ / name_).string(), std::strerror(errno)));
  f_ = ::fdopen(fd, "wb");
  if (!f_) {
    ::close(fd);
    throw io::WriteError(fmt::format("cannot write {}: {}", (dir_ / name_).string(), std::strerror(errno)));
  }
  pending_ = fmt::format("{}\n", kJournalFormat);
  flush();  // a journal that exists says what it is, even of no row yet
}

JournalWriter::~JournalWriter() {
  if (f_) std::fclose(f_);
  if (io::entry_type(dir_, rows_file_).empty()) ::unlinkat(dir_.fd(), name_.c_str(), 0);
}

void JournalWriter::add(std::uint64_t rows, const io::Sha256& digest) {
  pending_ += fmt::format("{} {}\n", rows, journal_digest(digest));
  noted_ = rows;
}

void JournalWriter::flush() {
  if (pending_.empty()) return;
  if (std::fwrite(pending_.data(), 1, pending_.size(), f_) != pending_.size() || std::fflush(f_) != 0)
    throw io::WriteError(fmt::format("cannot write {}: {}", (dir_ / name_).string(), std::strerror(errno)));
  pending_.clear();
  vouched_ = noted_;
}

std::optional<JournalReader> JournalReader::open(const fs::path& rows_path) {
  const fs::path p = rows_path.parent_path() / journal_name(rows_path.filename().string());
  if (io::entry_type(p).empty()) return std::nullopt;
  io::InputFile in(p);
  JournalReader r;
  r.path_ = p;
  std::string line;
  bool terminated = false;
  if (in.size() == 0) return r;  // made, then killed before its first line: vouches for nothing
  if (!in.line(line, terminated, 64) || !terminated || line != kJournalFormat)
    throw io::OutputError(fmt::format("{}: line 1: expected '{}': not a journal ibvs wrote", p.string(), kJournalFormat));
  while (in.line(line, terminated, 64)) {
    if (!terminated) break;  // the writer was killed mid-line
    const std::string want = fmt::format("{} ", r.digests_.size() + 1);
    if (!line.starts_with(want) || line.size() != want.size() + 16)
      throw io::OutputError(fmt::format("{}: line {}: expected '{}' and 16 hex digits, found '{}': not a journal ibvs "
                                        "wrote",
                                        p.string(), r.digests_.size() + 2, want, line.substr(0, 40)));
    r.digests_.push_back(line.substr(want.size()));
  }
  return r;
}

}  // namespace ibvs::experiment
