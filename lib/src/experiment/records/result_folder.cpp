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

bool all_digits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

/// The pid a lock file holds ("unknown" while its holder has not written it yet).
std::string holder_pid(int fd) {
  char buf[32] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  std::string s = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "";
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s.empty() || !all_digits(s) ? "unknown" : s;
}

/// The folders this process holds, so that its own folders are not taken for another run's.
std::vector<std::pair<dev_t, ino_t>>& held_here() {
  static std::vector<std::pair<dev_t, ino_t>> held;
  return held;
}

/// The traces a plan writes: exactly the names of its jobs (trace_name round-trips).
bool planned_trace(const std::string& name, const std::optional<Plan>& plan, bool sweep) {
  if (!plan || !name.ends_with(".csv")) return false;
  const auto number = [](std::string_view digits) -> std::optional<std::uint64_t> {
    if (!all_digits(digits) || digits.size() > 12) return std::nullopt;
    return std::stoull(std::string(digits));
  };
  std::optional<std::uint64_t> cell = 0, trial;
  const std::string_view stem = std::string_view(name).substr(0, name.size() - 4);
  if (sweep && stem.starts_with("cell_") && stem.find("_trial_") != std::string_view::npos) {
    const std::size_t mid = stem.find("_trial_");
    cell = number(stem.substr(5, mid - 5));
    trial = number(stem.substr(mid + 7));
  } else if (!sweep && stem.starts_with("trial_")) {
    trial = number(stem.substr(6));
  }
  if (!cell || !trial || *cell >= plan->cells()) return false;
  const auto c = static_cast<std::uint32_t>(*cell);
  return trace_name(c, *trial, sweep) == name && plan->local_of(c, *trial).has_value();
}

/// The plan of the run whose files DIR holds (its manifest), if it can be read.
std::optional<Plan> folder_plan(const fs::path& dir, bool& sweep) {
  try {
    const Manifest m = read_manifest(dir);
    sweep = m.kind == "sweep";
    return Plan(m.trials_per_cell, m.shard);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

std::uint64_t bytes_in(const fs::path& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 ? static_cast<std::uint64_t>(st.st_size) : 0;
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

std::string temp_base(const std::string& name) {
  const std::size_t at = name.rfind(".tmp.");
  if (at == std::string::npos || at == 0) return "";
  const std::string_view rest = std::string_view(name).substr(at + 5);
  const std::size_t dot = rest.find('.');
  const bool ok = dot == std::string_view::npos ? all_digits(rest) : all_digits(rest.substr(0, dot)) && all_digits(rest.substr(dot + 1));
  return ok ? name.substr(0, at) : "";
}

std::string journal_name(const std::string& rows_file) { return rows_file + ".journal"; }

fs::path free_sibling(const fs::path& dir) {
  fs::path base = dir;
  while (!base.empty() && !base.has_filename()) base = base.parent_path();  // "results/x/" -> "results/x"
  std::error_code ec;
  for (int n = 2;; ++n) {
    fs::path p = base;
    p += fmt::format("-{}", n);
    if (!fs::exists(fs::symlink_status(p, ec)) || n > 9999) return p;
  }
}

std::string trace_name(std::uint32_t cell, std::uint64_t trial, bool sweep) {
  return sweep ? fmt::format("cell_{:03}_trial_{:05}.csv", cell, trial) : fmt::format("trial_{:05}.csv", trial);
}

std::optional<std::string> live_holder(const fs::path& dir) {
  const int fd = ::open((dir / kLockName).c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  std::optional<std::string> pid;
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK)
    pid = holder_pid(fd);
  ::close(fd);
  return pid;
}

std::uint64_t count_rows(const fs::path& file) {
  try {
    io::InputFile in(file);
    std::uint64_t lines = 0;
    char buf[1 << 16];
    std::size_t n;
    while ((n = in.read(buf, sizeof buf)) > 0) lines += static_cast<std::uint64_t>(std::count(buf, buf + n, '\n'));
    return lines > 0 ? lines - 1 : 0;
  } catch (const io::OutputError&) {
    return 0;
  }
}

ResultFolder::ResultFolder(fs::path dir, bool read_only) : dir_(std::move(dir)) {
  if (dir_.empty()) throw io::OutputError("an empty output folder name; give a folder, e.g. --out results/x");
  std::error_code ec;
  if (!read_only) {
    // A result folder inside a folder another run is writing would mix two runs' files.
    const fs::path abs = fs::weakly_canonical(fs::absolute(dir_, ec), ec);
    for (fs::path p = abs.parent_path(); !p.empty(); p = p.parent_path()) {
      struct stat st {};
      bool ours = false;
      if (::stat(p.c_str(), &st) == 0)
        for (const auto& h : held_here()) ours = ours || (h.first == st.st_dev && h.second == st.st_ino);
      if (!ours)
        if (const auto pid = live_holder(p))
          throw io::OutputError(fmt::format("{} is inside {}, the folder of a running ibvs run (pid {}); choose an "
                                            "output folder outside it, or wait until that run ends",
                                            dir_.string(), p.string(), *pid));
      if (p == p.root_path()) break;
    }
    // ibvs writes into a new or empty folder, or one that holds its own files: never into '/' or a home folder.
    if (fs::is_directory(dir_, ec)) {
      bool any = false, ours = false;
      for (const auto& e : fs::directory_iterator(dir_, ec)) {
        const std::string name = e.path().filename().string();
        any = true;
        // ... or the replays of a study's trials (ibvs run --trial K writes DIR/trial_NNNNN).
        ours = ours || is_result_name(name) || name == kLockName || name == "traces" || name == "figures" ||
               is_result_name(temp_base(name)) || name.ends_with(".journal") ||
               ((name.starts_with("trial_") || name.starts_with("cell_")) && e.is_directory(ec));
        if (ours) break;
      }
      if (any && !ours)
        throw io::OutputError(fmt::format("{} is not empty and holds no ibvs result; ibvs writes only into a new or "
                                          "empty folder, or one holding its own results: choose another output folder",
                                          dir_.string()));
    }
    io::ensure_directory(dir_);
  }
  try {
    handle_ = io::Dir::open(dir_);
  } catch (const io::OutputError&) {
    if (read_only) return;
    throw;
  }
  const fs::path p = dir_ / kLockName;
  for (int attempt = 0; attempt < 8 && fd_ < 0; ++attempt) {
    const int fd = ::openat(handle_.fd(), kLockName, O_RDWR | O_CREAT | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0644);
    if (fd < 0 && errno == ELOOP)
      throw io::OutputError(fmt::format("{} is a symbolic link; ibvs never writes through a link: remove it (it is not "
                                        "a lock of ibvs's) or choose another output folder",
                                        p.string()));
    if (fd < 0 && read_only) return;  // a folder we only read may be unwritable (or full): read it unlocked
    if (fd < 0)
      throw io::OutputError(fmt::format("cannot write in {}: {} (creating {})", dir_.string(), std::strerror(errno),
                                        p.filename().string()));
    struct stat a {};
    if (::fstat(fd, &a) != 0 || !S_ISREG(a.st_mode)) {
      ::close(fd);
      throw io::OutputError(fmt::format("{} is not a regular file (it is not a lock of ibvs's): move it away or "
                                        "choose another output folder",
                                        p.string()));
    }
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
    struct stat b {};
    if (::fstatat(handle_.fd(), kLockName, &b, AT_SYMLINK_NOFOLLOW) == 0 && a.st_ino == b.st_ino && a.st_dev == b.st_dev) {
      // The pid only tells others who holds the lock: on a full disk it may not be written
      // (they read "unknown"), and the run goes on to say what it kept and how to finish.
      const std::string pid = fmt::format("{}\n", ::getpid());
      if (::ftruncate(fd, 0) == 0) (void)!::pwrite(fd, pid.data(), pid.size(), 0);
      fd_ = fd;
    } else {
      ::close(fd);
    }
  }
  if (fd_ < 0) throw io::OutputError(fmt::format("cannot lock {}: it keeps being replaced", p.string()));
  struct stat st {};
  if (::fstat(handle_.fd(), &st) == 0) held_here().emplace_back(st.st_dev, st.st_ino);
}

ResultFolder::~ResultFolder() {
  if (fd_ < 0) return;
  struct stat st {};
  if (::fstat(handle_.fd(), &st) == 0) {
    auto& held = held_here();
    const auto it = std::find(held.begin(), held.end(), std::make_pair(st.st_dev, st.st_ino));
    if (it != held.end()) held.erase(it);
  }
  ::unlinkat(handle_.fd(), kLockName, 0);  // while still holding it: see the check in the constructor
  ::close(fd_);
}

std::string ResultFolder::checked_traces_type() const {
  const std::string type = io::entry_type(handle_, "traces");
  if (!type.empty() && type != "folder")
    throw io::OutputError(type == "symbolic link"
                              ? fmt::format("{} is a symbolic link; ibvs writes its traces only into a folder it "
                                            "made, never through a link: remove the link or choose another output "
                                            "folder",
                                            (dir_ / "traces").string())
                              : fmt::format("{} is a {}, not the folder of traces ibvs writes; move it away or choose "
                                            "another output folder",
                                            (dir_ / "traces").string(), type));
  return type;
}

void ResultFolder::claim(bool force) {
  std::vector<fs::path> results, rows, empty, kept, odd;
  std::error_code ec;
  bool sweep = false;
  const std::optional<Plan> plan = folder_plan(dir_, sweep);
  const std::string traces_type = checked_traces_type();
  auto consider = [&](const fs::path& path, bool in_traces) {
    const std::string name = path.filename().string();
    const auto owned = [&](const std::string& n) { return in_traces ? planned_trace(n, plan, sweep) : is_result_name(n); };
    std::string base = temp_base(name);
    bool journal = false;
    if (!in_traces && base.empty() && name.ends_with(".journal")) {
      base = temp_base(name.substr(0, name.size() - 8));
      journal = base == "trials.csv";
      if (!journal) return;
    }
    const bool temp = !base.empty() && owned(base);
    const bool result = !temp && owned(name);
    if (!temp && !result) return;  // not ours: never touched
    const std::string type = io::entry_type(path);
    if (type != "file") {
      if (result) odd.push_back(path);
      return;
    }
    if (result) results.push_back(path);
    else if (journal) rows.push_back(path);  // goes with its rows file
    else if (bytes_in(path) == 0) empty.push_back(path);
    else if (!in_traces && base == "trials.csv" && count_rows(path) > 0) rows.push_back(path);
    else if (!in_traces && base == "trials.csv") empty.push_back(path);  // a header, no row
    else kept.push_back(path);
  };
  for (const auto& e : fs::directory_iterator(dir_, ec)) consider(e.path(), false);
  if (traces_type == "folder")
    for (const auto& e : fs::directory_iterator(dir_ / "traces", ec)) consider(e.path(), true);
  std::sort(results.begin(), results.end());
  std::sort(rows.begin(), rows.end());
  std::sort(kept.begin(), kept.end());

  if (!odd.empty())
    throw io::OutputError(fmt::format("{} is not a file that ibvs wrote (a {}), but has the name of one; move it away "
                                      "or choose another output folder (--force replaces only files ibvs wrote)",
                                      odd[0].string(), io::entry_type(odd[0])));
  auto remove_all = [&](const std::vector<fs::path>& files) {
    for (const auto& f : files)
      if (!fs::remove(f, ec) && ec)
        throw io::OutputError(fmt::format("cannot remove {}: {}", f.string(), ec.message()));
  };
  remove_all(empty);  // temporaries of failed writes that hold nothing
  // A journal whose rows file is gone certifies nothing.
  std::vector<fs::path> row_data;
  for (const auto& f : rows) {
    if (!f.filename().string().ends_with(".journal")) row_data.push_back(f);
    else if (io::entry_type(f.parent_path() / f.stem()).empty()) fs::remove(f, ec);
  }
  const auto names = [&](const std::vector<fs::path>& files) {
    std::string s;
    for (const auto& f : files) s += (s.empty() ? "" : ", ") + fs::relative(f, dir_, ec).string();
    return s.size() > 160 ? s.substr(0, 157) + "..." : s;
  };
  if (!force) {
    // Where this run could go instead: a study's rows are never one --force away from deletion in a message.
    const std::string elsewhere = fmt::format("write this run elsewhere, e.g. --out {}", shell_word(free_sibling(dir_).string()));
    bool study = !row_data.empty();
    for (const auto& f : results) study = study || f.filename() == "trials.csv";
    // The run these files belong to, for the --resume command.
    std::string theirs;
    bool finished = true;
    if (io::entry_type(handle_, kManifestName) == "file") {
      try {
        const Manifest m = read_manifest(dir_);
        theirs = fmt::format("{} {} --resume {}", shell_word(command_name()), m.kind == "sweep" ? "sweep" : "mc",
                             shell_word(dir_.string()));
        finished = m.rows && m.rows->complete;
      } catch (const io::OutputError&) {
      }
    }
    if (!row_data.empty()) {
      std::uint64_t n = 0;
      for (const auto& f : row_data) n += count_rows(f);
      throw io::OutputError(
          theirs.empty()
              ? fmt::format("{} holds {} rows of an unfinished run ({}) but no readable manifest.json saying which "
                            "config made them; {}",
                            dir_.string(), n, row_data[0].filename().string(), elsewhere)
              : fmt::format("{} holds {} finished rows of an unfinished run ({}); finish it with\n  {}\nor {}",
                            dir_.string(), n, row_data[0].filename().string(), theirs, elsewhere));
    }
    if (!kept.empty())
      throw io::OutputError(fmt::format("{} holds temporaries of an earlier run that are not empty ({}); they are kept: "
                                        "look at them and remove them by hand{}, or {}",
                                        dir_.string(), names(kept),
                                        study ? "" : " (or pass --force to remove them with the earlier results)",
                                        elsewhere));
    if (!results.empty()) {
      // A run's trace may be replaced with --force; a study's rows are only ever named.
      const std::string refuse =
          study ? elsewhere
                : "pass --force to replace them (only the files ibvs wrote are removed), or " + elsewhere;
      throw io::OutputError(
          !finished && !theirs.empty()
              ? fmt::format("{} holds the results of an earlier run ({}) that did not finish; finish it with\n  {}\nor {}",
                            dir_.string(), names(results), theirs, refuse)
              : fmt::format("{} holds the results of an earlier run ({}); {}", dir_.string(), names(results), refuse));
    }
    return;
  }
  remove_all(results);
  remove_all(rows);
  remove_all(kept);
  if (traces_type == "folder") fs::remove(dir_ / "traces", ec);  // only when empty: it may hold files of the user's
}

void ResultFolder::claim_for_resume(std::string kind) {
  kind_ = std::move(kind);
  if (checked_traces_type().empty()) return;
  bool sweep = false;
  const std::optional<Plan> plan = folder_plan(dir_, sweep);
  std::error_code ec;
  std::vector<fs::path> partial;
  for (const auto& e : fs::directory_iterator(dir_ / "traces", ec)) {
    const std::string name = e.path().filename().string();
    const std::string base = temp_base(name);
    if (!base.empty() && planned_trace(base, plan, sweep) && io::entry_type(e.path()) == "file") partial.push_back(e.path());
  }
  for (const auto& f : partial) fs::remove(f, ec);  // a killed trial's trace: the resume runs the trial again
}

std::vector<fs::path> ResultFolder::row_files() const {
  std::vector<fs::path> files;
  if (io::entry_type(handle_, "trials.csv") == "file") files.push_back(dir_ / "trials.csv");
  std::vector<fs::path> tmp;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir_, ec)) {
    const std::string name = e.path().filename().string();
    if (temp_base(name) == "trials.csv") tmp.push_back(e.path());  // a link or a FIFO is refused by its reader
  }
  std::sort(tmp.begin(), tmp.end());
  files.insert(files.end(), tmp.begin(), tmp.end());
  return files;
}

void ResultFolder::remove_stale_rows() const {
  std::error_code ec;
  for (const auto& f : row_files())
    if (f.filename() != "trials.csv") {
      fs::remove(f, ec);
      fs::remove(f.parent_path() / journal_name(f.filename().string()), ec);
    }
}

std::string ResultFolder::resume_command() const {
  if (kind_.empty()) return "";
  return fmt::format("{} {} --resume {}", shell_word(command_name()), kind_ == "sweep" ? "sweep" : "mc",
                     shell_word(dir_.string()));
}

std::string ResultFolder::finish_hint(std::uint64_t rows_kept, const fs::path& rows_file) const {
  const std::string cmd = resume_command();
  if (rows_kept == 0 && io::entry_type(handle_, kManifestName).empty())
    return "nothing was run; make room (or choose another output folder) and run the same command again";
  std::string s = rows_kept == 0 ? std::string("nothing new was written")
                                 : fmt::format("{} finished rows are kept in {}", rows_kept, rows_file.string());
  if (!cmd.empty())
    s += fmt::format("; to finish the run, make room (or add --out OTHER_FOLDER to finish it elsewhere) and run\n  {}",
                     cmd);
  return s;
}

void ResultFolder::write_file(const std::string& name, std::string_view text) const {
  io::AtomicFile f(handle_, name, true);
  f.write(text);
  f.commit();
}

}  // namespace ibvs::experiment
