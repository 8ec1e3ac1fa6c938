#include "ibvs/io/atomic_file.hpp"

#include <cerrno>
#include <cstring>
#include <system_error>

#include <fmt/format.h>
#include <unistd.h>

namespace ibvs::io {

namespace fs = std::filesystem;

AtomicFile::AtomicFile(fs::path path, bool overwrite) : path_(std::move(path)), overwrite_(overwrite) {
  std::error_code ec;
  if (!overwrite_ && fs::exists(fs::symlink_status(path_, ec)))
    throw OutputError(fmt::format("{} exists; pass --force to overwrite it", path_.string()));
  // Never over a temporary that is there already: it may be the rows of a killed run with our pid.
  for (int n = 0; n < 1000; ++n) {
    tmp_ = path_;
    tmp_ += n == 0 ? fmt::format(".tmp.{}", ::getpid()) : fmt::format(".tmp.{}.{}", ::getpid(), n);
    f_ = std::fopen(tmp_.c_str(), "wbx");
    if (f_ || errno != EEXIST) break;
  }
  if (!f_) throw WriteError(fmt::format("cannot write {}: {}", tmp_.string(), std::strerror(errno)));
  std::setvbuf(f_, nullptr, _IOFBF, 1 << 16);
}

void AtomicFile::discard() {
  std::error_code ec;
  if (!keep_ || written_ <= prefix_) fs::remove(tmp_, ec);
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  if (f_) std::fclose(f_);  // what stdio still holds goes to disk if it can
  f_ = nullptr;
  discard();
}

void AtomicFile::write(std::string_view s) {
  if (!f_) throw WriteError(fmt::format("cannot write {}: already closed", tmp_.string()));
  if (std::fwrite(s.data(), 1, s.size(), f_) != s.size())
    throw WriteError(fmt::format("cannot write {}: {}", tmp_.string(), std::strerror(errno)));
  written_ += s.size();
}

void AtomicFile::flush() {
  if (f_ && std::fflush(f_) != 0)
    throw WriteError(fmt::format("cannot write {}: {}", tmp_.string(), std::strerror(errno)));
}

void AtomicFile::commit() {
  const auto fail = [&](int err) {
    if (f_) std::fclose(f_);
    f_ = nullptr;
    discard();
    return WriteError(fmt::format("cannot write {}: {}", tmp_.string(), std::strerror(err)));
  };
  if (std::fflush(f_) != 0 || ::fsync(::fileno(f_)) != 0) throw fail(errno);
  const int closed = std::fclose(f_);
  f_ = nullptr;
  if (closed != 0) throw fail(errno);
  std::error_code ec;
  if (!overwrite_ && fs::exists(fs::symlink_status(path_, ec)))  // appeared while we ran (not through ibvs: the folder is locked)
    throw WriteError(fmt::format("{} appeared while running; the result is left in {}", path_.string(), tmp_.string()));
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const int err = errno;
    discard();
    throw WriteError(fmt::format("cannot rename {} to {}: {}", tmp_.string(), path_.string(), std::strerror(err)));
  }
  committed_ = true;
}

void ensure_directory(const fs::path& dir) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(dir, ec);
  if (fs::is_symlink(st) && !fs::exists(fs::status(dir, ec)))
    throw OutputError(fmt::format("{} is a symbolic link to {}, which does not exist; create that folder or choose "
                                  "another output folder",
                                  dir.string(), fs::read_symlink(dir, ec).string()));
  if (fs::exists(fs::status(dir, ec)) && !fs::is_directory(fs::status(dir, ec)))
    throw OutputError(fmt::format("{} is a file, not a folder; choose another output folder", dir.string()));
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw OutputError(fmt::format("cannot create folder {}: {}", dir.string(), ec ? ec.message() : "not a folder"));
}

}  // namespace ibvs::io
