#include "ibvs/experiment/records/result_folder.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <system_error>

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ibvs/experiment/records/manifest.hpp"
#include "ibvs/io/atomic_file.hpp"

namespace ibvs::experiment {

namespace fs = std::filesystem;

namespace {

std::string& command_name_storage() {
  static std::string name = "ibvs";
  return name;
}

constexpr const char* kResults[] = {"trials.csv", "summary.json", "sweep.csv", kManifestName, "trace.csv", "run.json"};

bool starts_with_any_temp(const std::string& name) {
  for (const char* r : kResults)
    if (name.starts_with(std::string(r) + ".tmp.")) return true;
  return false;
}

/// The pid a lock file holds ("unknown" while its holder has not written it yet).
std::string holder_pid(int fd) {
  char buf[32] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  std::string s = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "";
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s.empty() ? "unknown" : s;
}

}  // namespace

void set_command_name(std::string name) { command_name_storage() = std::move(name); }
const std::string& command_name() { return command_name_storage(); }

std::string shell_word(const std::string& s) {
  const bool plain = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || std::strchr("_./-:=@%+,", c);
  });
  if (plain) return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

bool is_result_name(const std::string& name) {
  return std::find(std::begin(kResults), std::end(kResults), name) != std::end(kResults);
}

bool is_trace_name(const std::string& name) {
  return name.ends_with(".csv") && (name.starts_with("trial_") || name.starts_with("cell_"));
}

std::uint64_t count_rows(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::uint64_t lines = 0;
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) lines += static_cast<std::uint64_t>(std::count(buf, buf + in.gcount(), '\n'));
  return lines > 0 ? lines - 1 : 0;
}

ResultFolder::ResultFolder(fs::path dir, bool read_only) : dir_(std::move(dir)) {
  if (!read_only) io::ensure_directory(dir_);
  const fs::path p = dir_ / kLockName;
  for (int attempt = 0; attempt < 8 && fd_ < 0; ++attempt) {
    const int fd = ::open(p.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0 && read_only) return;  // a folder we only read may be unwritable (or full): read it unlocked
    if (fd < 0)
      throw io::OutputError(fmt::format("cannot write in {}: {} (creating {})", dir_.string(), std::strerror(errno),
                                        p.filename().string()));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      const std::string pid = holder_pid(fd);
      ::close(fd);
      if (err == EWOULDBLOCK)
        throw io::OutputError(fmt::format("{} is in use by another ibvs run (pid {}); wait until it ends, or choose "
                                          "another output folder",
                                          dir_.string(), pid));
      throw io::OutputError(fmt::format("cannot lock {}: {}", p.string(), std::strerror(err)));
    }
    // The holder before us removes the file as it ends: make sure we locked the one that is there.
    struct stat a {}, b {};
    if (::fstat(fd, &a) == 0 && ::stat(p.c_str(), &b) == 0 && a.st_ino == b.st_ino && a.st_dev == b.st_dev) {
      const std::string pid = fmt::format("{}\n", ::getpid());
      const bool wrote = ::ftruncate(fd, 0) == 0 && ::pwrite(fd, pid.data(), pid.size(), 0) == static_cast<ssize_t>(pid.size());
      if (!wrote && !read_only) {
        const int err = errno;
        ::close(fd);
        ::unlink(p.c_str());
        throw io::OutputError(fmt::format("cannot write in {}: {}", dir_.string(), std::strerror(err)));
      }
      fd_ = fd;
    } else {
      ::close(fd);
    }
  }
  if (fd_ < 0) throw io::OutputError(fmt::format("cannot lock {}: it keeps being replaced", p.string()));
}

ResultFolder::~ResultFolder() {
  if (fd_ < 0) return;
  ::unlink((dir_ / kLockName).c_str());  // while still holding it: see the check in the constructor
  ::close(fd_);
}

void ResultFolder::claim(bool force) {
  std::vector<fs::path> results, rows, leftovers, odd;
  std::error_code ec;
  auto consider = [&](const fs::directory_entry& e, bool in_traces) {
    const std::string name = e.path().filename().string();
    const bool temp = in_traces ? name.find(".csv.tmp.") != std::string::npos && is_trace_name(name.substr(0, name.find(".tmp.")))
                                : starts_with_any_temp(name);
    const bool result = in_traces ? is_trace_name(name) : is_result_name(name);
    if (!temp && !result) return;  // not ours: never touched
    if (!e.is_regular_file(ec) || e.is_symlink(ec)) {
      if (result) odd.push_back(e.path());
      return;
    }
    if (result) results.push_back(e.path());
    else if (!in_traces && name.starts_with("trials.csv.tmp.") && count_rows(e.path()) > 0) rows.push_back(e.path());
    else leftovers.push_back(e.path());
  };
  for (const auto& e : fs::directory_iterator(dir_, ec)) consider(e, false);
  const fs::path traces = dir_ / "traces";
  const bool traces_dir = fs::is_directory(fs::symlink_status(traces, ec));
  if (traces_dir)
    for (const auto& e : fs::directory_iterator(traces, ec)) consider(e, true);
  std::sort(results.begin(), results.end());
  std::sort(rows.begin(), rows.end());

  if (!odd.empty())
    throw io::OutputError(fmt::format("{} is not a file that ibvs wrote (a {}), but has the name of one; move it away "
                                      "or choose another output folder (--force replaces only files ibvs wrote)",
                                      odd[0].string(), fs::is_directory(odd[0], ec) ? "folder" : "special file"));
  auto remove_all = [&](const std::vector<fs::path>& files) {
    for (const auto& f : files)
      if (!fs::remove(f, ec) && ec)
        throw io::OutputError(fmt::format("cannot remove {}: {}", f.string(), ec.message()));
  };
  remove_all(leftovers);  // temporaries of failed writes hold nothing a resume could use
  if (!force) {
    // The run these files belong to, for the --resume command.
    std::string theirs;
    bool finished = true;
    if (fs::exists(dir_ / kManifestName)) {
      try {
        const Manifest m = read_manifest(dir_);
        theirs = fmt::format("{} {} --resume {}", shell_word(command_name()), m.kind == "sweep" ? "sweep" : "mc",
                             shell_word(dir_.string()));
        finished = m.rows && m.rows->complete;
      } catch (const io::OutputError&) {
      }
    }
    if (!rows.empty()) {
      std::uint64_t n = 0;
      for (const auto& f : rows) n += count_rows(f);
      throw io::OutputError(
          theirs.empty()
              ? fmt::format("{} holds {} rows of an unfinished run ({}) but no manifest.json saying which config made "
                            "them; pass --force to discard them, or choose another output folder",
                            dir_.string(), n, rows[0].filename().string())
              : fmt::format("{} holds {} finished rows of an unfinished run ({}); finish it with\n  {}\nor pass "
                            "--force to discard them, or choose another output folder",
                            dir_.string(), n, rows[0].filename().string(), theirs));
    }
    if (!results.empty()) {
      std::string names;
      for (const auto& f : results) names += (names.empty() ? "" : ", ") + fs::relative(f, dir_, ec).string();
      if (names.size() > 120) names = names.substr(0, 117) + "...";
      const std::string refuse = "pass --force to replace them (only the files ibvs wrote are removed), or choose "
                                "another output folder";
      throw io::OutputError(
          !finished && !theirs.empty()
              ? fmt::format("{} holds the results of an earlier run ({}) that did not finish; finish it with\n  {}\nor {}",
                            dir_.string(), names, theirs, refuse)
              : fmt::format("{} holds the results of an earlier run ({}); {}", dir_.string(), names, refuse));
    }
    return;
  }
  remove_all(results);
  remove_all(rows);
  if (traces_dir) fs::remove(traces, ec);  // only when empty: it may hold files of the user's
}

std::vector<fs::path> ResultFolder::row_files() const {
  std::vector<fs::path> files;
  std::error_code ec;
  if (fs::is_regular_file(dir_ / "trials.csv", ec)) files.push_back(dir_ / "trials.csv");
  std::vector<fs::path> tmp;
  for (const auto& e : fs::directory_iterator(dir_, ec))
    if (e.path().filename().string().starts_with("trials.csv.tmp.")) tmp.push_back(e.path());
  std::sort(tmp.begin(), tmp.end());
  files.insert(files.end(), tmp.begin(), tmp.end());
  return files;
}

void ResultFolder::remove_stale_rows() const {
  std::error_code ec;
  for (const auto& f : row_files())
    if (f.filename() != "trials.csv") fs::remove(f, ec);
}

std::string ResultFolder::resume_command() const {
  if (kind_.empty()) return "";
  return fmt::format("{} {} --resume {}", shell_word(command_name()), kind_ == "sweep" ? "sweep" : "mc",
                     shell_word(dir_.string()));
}

std::string ResultFolder::finish_hint(std::uint64_t rows_kept, const fs::path& rows_file) const {
  const std::string cmd = resume_command();
  std::string s = fmt::format("{} finished rows are kept in {}", rows_kept, rows_file.string());
  if (!cmd.empty())
    s += fmt::format("; to finish the run, make room (or add --out OTHER_FOLDER to finish it elsewhere) and run\n  {}",
                     cmd);
  return s;
}

void ResultFolder::write_file(const std::string& name, std::string_view text) const {
  io::AtomicFile f(dir_ / name, true);
  f.write(text);
  f.commit();
}

}  // namespace ibvs::experiment
