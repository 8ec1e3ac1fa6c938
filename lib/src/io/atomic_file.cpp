#include "ibvs/io/atomic_file.hpp"

#include <cerrno>
#include <cstring>
#include <system_error>

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

namespace ibvs::io {

namespace fs = std::filesystem;

AtomicFile::AtomicFile(fs::path path, bool overwrite) : path_(std::move(path)), overwrite_(overwrite) {
  const fs::path parent = path_.has_parent_path() ? path_.parent_path() : fs::path(".");
  try {
    dir_ = Dir::open(parent);
  } catch (const OutputError& e) {
    throw WriteError(e.what());
  }
  name_ = path_.filename().string();
  create(overwrite);
}

AtomicFile::AtomicFile(const Dir& dir, const std::string& name, bool overwrite)
    : dir_(dir), name_(name), path_(dir / name), overwrite_(overwrite) {
  create(overwrite);
}

void AtomicFile::create(bool overwrite) {
  if (!overwrite && !entry_type(dir_, name_).empty())
    throw OutputError(fmt::format("{} exists; pass --force to overwrite it", path_.string()));
  // Never over a temporary that is there already: it may be the rows of a killed run with our pid.
  // O_EXCL also refuses a symbolic link planted under the temporary's name.
  int fd = -1;
  for (int n = 0; n < 1000; ++n) {
    tmp_name_ = name_ + (n == 0 ? fmt::format(".tmp.{}", ::getpid()) : fmt::format(".tmp.{}.{}", ::getpid(), n));
    fd = ::openat(dir_.fd(), tmp_name_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd >= 0 || errno != EEXIST) break;
  }
  tmp_ = dir_ / tmp_name_;
  if (fd < 0) throw WriteError(fmt::format("cannot write {}: {}", tmp_.string(), std::strerror(errno)));
  f_ = ::fdopen(fd, "wb");
  if (!f_) {
    const int err = errno;
    ::close(fd);
    ::unlinkat(dir_.fd(), tmp_name_.c_str(), 0);
    throw WriteError(fmt::format("cannot write {}: {}", tmp_.string(), std::strerror(err)));
  }
  std::setvbuf(f_, nullptr, _IOFBF, 1 << 16);
}

void AtomicFile::discard() {
  if (!keep_ || written_ <= prefix_) ::unlinkat(dir_.fd(), tmp_name_.c_str(), 0);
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

void AtomicFile::sync() {
  if (!f_) throw WriteError(fmt::format("cannot write {}: already closed", tmp_.string()));
  if (std::fflush(f_) != 0 || ::fsync(::fileno(f_)) != 0)
    throw WriteError(fmt::format("cannot write {}: {}", tmp_.string(), std::strerror(errno)));
}

void AtomicFile::commit() {
  const auto fail = [&](int err) {
    if (f_) std::fclose(f_);
    f_ = nullptr;
    discard();
    return WriteError(fmt::format("cannot write {}: {}", tmp_.string(), std::strerror(err)));
  };
  if (!f_) throw WriteError(fmt::format("cannot write {}: already closed", tmp_.string()));
  if (std::fflush(f_) != 0 || ::fsync(::fileno(f_)) != 0) throw fail(errno);
  const int closed = std::fclose(f_);
  f_ = nullptr;
  if (closed != 0) throw fail(errno);
  if (!overwrite_ && !entry_type(dir_, name_).empty())  // appeared while we ran (not through ibvs: the folder is locked)
    throw WriteError(fmt::format("{} appeared while running; the result is left in {}", path_.string(), tmp_.string()));
  if (::renameat(dir_.fd(), tmp_name_.c_str(), dir_.fd(), name_.c_str()) != 0) {
    const int err = errno;
    discard();
    const std::string what = entry_type(dir_, name_);
    throw WriteError(what == "folder" ? fmt::format("cannot write {}: a folder is in the way", path_.string())
                                      : fmt::format("cannot rename {} to {}: {}", tmp_.string(), path_.string(),
                                                    std::strerror(err)));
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
