#include "ibvs/io/dir.hpp"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ibvs/io/atomic_file.hpp"

namespace ibvs::io {

namespace fs = std::filesystem;

namespace {

std::string type_of(const struct stat& st) {
  if (S_ISREG(st.st_mode)) return "file";
  if (S_ISDIR(st.st_mode)) return "folder";
  if (S_ISLNK(st.st_mode)) return "symbolic link";
  if (S_ISFIFO(st.st_mode)) return "FIFO";
  if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)) return "device";
  if (S_ISSOCK(st.st_mode)) return "socket";
  return "special file";
}

std::shared_ptr<const int> own_fd(int fd) {
  return std::shared_ptr<const int>(new int(fd), [](const int* p) {
    ::close(*p);
    delete p;
  });
}

}  // namespace

Dir Dir::open(const fs::path& path) {
  const int fd = ::open(path.empty() ? "." : path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0)
    throw OutputError(fmt::format("cannot open folder {}: {}", path.string(), std::strerror(errno)));
  Dir d;
  d.fd_ = own_fd(fd);
  d.path_ = path;
  return d;
}

Dir Dir::sub(const std::string& name, bool create) const {
  const fs::path p = path_ / name;
  if (create && ::mkdirat(fd(), name.c_str(), 0755) != 0 && errno != EEXIST)
    throw OutputError(fmt::format("cannot create folder {}: {}", p.string(), std::strerror(errno)));
  const int fd = ::openat(this->fd(), name.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    const std::string what = entry_type(*this, name);
    if (what == "symbolic link")
      throw OutputError(fmt::format("{} is a symbolic link; ibvs writes only into folders it made, never through a "
                                    "link: remove the link or choose another output folder",
                                    p.string()));
    if (!what.empty() && what != "folder")
      throw OutputError(fmt::format("{} is a {}, not a folder; move it away or choose another output folder",
                                    p.string(), what));
    throw OutputError(fmt::format("cannot open folder {}: {}", p.string(), std::strerror(err)));
  }
  Dir d;
  d.fd_ = own_fd(fd);
  d.path_ = p;
  return d;
}

std::string entry_type(const Dir& dir, const std::string& name) {
  struct stat st {};
  if (::fstatat(dir.fd(), name.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0) return "";
  return type_of(st);
}

std::string entry_type(const fs::path& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return "";
  return type_of(st);
}

InputFile::InputFile(const Dir& dir, const std::string& name) : path_(dir / name) { open_checked(dir.fd(), name); }

InputFile::InputFile(const fs::path& path) : path_(path) { open_checked(AT_FDCWD, path.string()); }

void InputFile::open_checked(int dirfd, const std::string& name) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer; O_NOFOLLOW: the last component is no link.
  const int fd = ::openat(dirfd, name.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    if (err == ELOOP)
      throw OutputError(fmt::format("{} is a symbolic link, not a regular file; ibvs reads its results only from "
                                    "regular files",
                                    path_.string()));
    throw OutputError(fmt::format("cannot read {}: {}", path_.string(), std::strerror(err)));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    const std::string what = ::fstat(fd, &st) == 0 ? type_of(st) : "unreadable entry";
    ::close(fd);
    throw OutputError(fmt::format("{} is a {}, not a regular file; ibvs reads its results only from regular files",
                                  path_.string(), what));
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  fd_ = fd;
  size_ = static_cast<std::uint64_t>(st.st_size);
}

InputFile::~InputFile() {
  if (fd_ >= 0) ::close(fd_);
}

std::size_t InputFile::read(char* buf, std::size_t n) {
  while (true) {
    const ssize_t got = ::read(fd_, buf, n);
    if (got >= 0) return static_cast<std::size_t>(got);
    if (errno != EINTR) throw OutputError(fmt::format("cannot read {}: {}", path_.string(), std::strerror(errno)));
  }
}

bool InputFile::line(std::string& out, bool& terminated, std::size_t max_line) {
  constexpr std::size_t kBuf = std::size_t(1) << 16;
  if (!buf_) buf_ = std::make_unique<char[]>(kBuf);
  out.clear();
  while (true) {
    if (pos_ == end_) {
      if (eof_) break;
      end_ = read(buf_.get(), kBuf);
      pos_ = 0;
      if (end_ == 0) {
        eof_ = true;
        break;
      }
    }
    const char* start = buf_.get() + pos_;
    const auto* nl = static_cast<const char*>(std::memchr(start, '\n', end_ - pos_));
    const std::size_t take = nl ? static_cast<std::size_t>(nl - start) : end_ - pos_;
    if (out.size() + take > max_line)
      throw OutputError(fmt::format("{}: line {} is longer than {} bytes: not a file ibvs wrote", path_.string(),
                                    lines_ + 1, max_line));
    out.append(start, take);
    pos_ += take;
    if (nl) {
      ++pos_;
      ++lines_;
      terminated = true;
      return true;
    }
  }
  terminated = false;
  if (out.empty()) return false;
  ++lines_;
  return true;
}

}  // namespace ibvs::io
