// The result folder's rules (docs/results.md), driving the real binary: the
// lock, earlier results and --force, an unfinished run's rows, a full disk,
// edited shards, signals, exit codes by class and the commands hints print.
#include <sys/mount.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <map>
#include <set>
#include <thread>

#include "cluster_support.hpp"
#include "support/killed_run.hpp"
#include "support/process.hpp"

using namespace ibvs::test;
using namespace ibvs::test::cluster;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

/// The command a message asks to run: the first line that starts with two
/// spaces and this binary (every hint is printed so).
std::string hint_command(const std::string& out) {
  std::stringstream ss(out);
  std::string line;
  while (std::getline(ss, line))
    if (line.rfind(std::string("  ") + IBVS_BINARY, 0) == 0) return line.substr(2);
  return "";
}

/// Whole data rows in a folder's temporary trials file (0 when none yet).
std::size_t temp_rows(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().filename().string().rfind("trials.csv.tmp.", 0) == 0 && e.path().extension() != ".journal") {
      const std::string t = read_file(e.path());
      const auto lines = static_cast<std::size_t>(std::count(t.begin(), t.end(), '\n'));
      return lines > 0 ? lines - 1 : 0;
    }
  return 0;
}

/// Files whose name holds ".tmp.", and files of 0 bytes, in a folder (and traces/).
std::vector<std::string> temporaries_and_empty(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec)) {
    if (!e.is_regular_file()) continue;
    const std::string name = e.path().filename().string();
    if (name.find(".tmp.") != std::string::npos || e.file_size() == 0) out.push_back(e.path().string());
  }
  return out;
}

/// Every row of a trials.csv ends in '\n' and the trials are 0, 1, 2, ... (a prefix in order).
void require_whole_prefix(const std::string& text) {
  REQUIRE(!text.empty());
  REQUIRE(text.back() == '\n');
  const auto t = parse_csv(text);
  for (std::size_t k = 1; k < t.size(); ++k) REQUIRE(t[k][0] == std::to_string(k - 1));
}

/// A field of a trials.csv row text replaced (fields as parse_csv splits them; no quoting in these rows).
std::string with_field(const std::string& row, std::size_t field, const std::string& value) {
  std::size_t at = 0;
  for (std::size_t i = 0; i < field; ++i) at = row.find(',', at) + 1;
  const std::size_t end = row.find(',', at);
  return row.substr(0, at) + value + row.substr(end);
}

}  // namespace

TEST_CASE("folder: a second mc into a folder in use is refused with the holder's pid, and the first's results are intact",
          "[folder]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  const auto out = d / "o";
  const pid_t pid = spawn_ibvs({"mc", cfg, "--trials", "100000000", "--threads", "1", "-q", "--out", out.string()},
                               d / "log");
  REQUIRE(wait_for([&] { return temp_rows(out) > 0; }));
  const RunResult second = run_ibvs("mc " + q(cfg) + " --trials 5 -q --force --out " + q(out));
  INFO(second.out);
  CHECK(second.status == 2);
  CHECK_THAT(second.out, Catch::Contains("in use by another ibvs run (pid " + std::to_string(pid) + ")"));
  CHECK(temp_rows(out) > 0);  // not deleted, even with --force
  ::kill(pid, SIGINT);
  CHECK(wait_exit(pid, std::chrono::seconds(60)) == 1);  // interrupted: started, not finished as asked
  const std::string text = read_file(out / "trials.csv");
  require_whole_prefix(text);
  CHECK(parse_csv(text).size() > 1);
  CHECK(json::parse(read_file(out / "summary.json"))["partial"] == true);
  CHECK(temporaries_and_empty(out).empty());
  CHECK_FALSE(fs::exists(out / ".ibvs.lock"));  // released and removed at the end
  // Free again: a new run is refused for the earlier result only, not for a lock.
  const RunResult third = run_ibvs("mc " + q(cfg) + " --trials 5 -q --out " + q(out));
  CHECK(third.status == 2);
  CHECK_THAT(third.out, Catch::Contains("holds the results of an earlier run") && Catch::Contains("--resume"));
}

TEST_CASE("folder: a rerun into a killed run's folder keeps its rows and names the --resume command, which works",
          "[folder]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  REQUIRE(run_ibvs("mc " + q(cfg) + " --threads 2 -q --out " + q(d / "ref")).status == 0);
  fake_killed_run(d / "ref", d / "o", 9);
  const std::string rows = read_file(d / "o" / "trials.csv.tmp.99999");

  for (const char* extra : {"", " --set control.gain=1.2"}) {  // the same config, or another one
    const RunResult r = run_ibvs("mc " + q(cfg) + " --threads 2 -q --out " + q(d / "o") + extra);
    INFO(r.out);
    CHECK(r.status == 2);
    CHECK_THAT(r.out, Catch::Contains("9 finished rows of an unfinished run") && Catch::Contains("--out") &&
                          !Catch::Contains("--force"));
    CHECK(read_file(d / "o" / "trials.csv.tmp.99999") == rows);
  }
  const RunResult refused = run_ibvs("mc " + q(cfg) + " -q --out " + q(d / "o"));
  const std::string cmd = hint_command(refused.out);
  INFO(refused.out);
  REQUIRE(cmd.find("--resume") != std::string::npos);
  const RunResult r = run_shell_closed(cmd);  // pasted as printed: no CONFIG, no --trials
  INFO(r.out);
  REQUIRE(r.status == 0);
  require_same_results(d / "ref", d / "o", false);
  CHECK(temporaries_and_empty(d / "o").empty());
}

TEST_CASE("folder: --force replaces every file ibvs wrote there, and nothing else", "[folder]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  const auto out = d / "o";
  REQUIRE(run_ibvs("sweep " + q(cfg) + " --trials 2 --vary control.gain=1,1.5 --traces -q --out " + q(out)).status == 0);
  REQUIRE(fs::exists(out / "sweep.csv"));
  REQUIRE(fs::exists(out / "traces" / "cell_001_trial_00001.csv"));
  d.write("o/notes.txt", "mine");
  d.write("o/traces/plot.py", "mine too");
  d.write("o/trace.csv.tmp.123", "");  // an empty leftover of a failed write

  const RunResult r = run_ibvs("mc " + q(cfg) + " --trials 3 -q --force --out " + q(out));
  INFO(r.out);
  REQUIRE(r.status == 0);
  std::set<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(out)) names.insert(fs::relative(e.path(), out).string());
  const std::set<std::string> want = {"manifest.json", "notes.txt", "summary.json", "traces", "traces/plot.py",
                                      "trials.csv"};
  CHECK(names == want);
  CHECK(read_file(out / "notes.txt") == "mine");
  CHECK(json::parse(read_file(out / "summary.json"))["kind"] == "monte_carlo");
  CHECK(parse_csv(read_file(out / "trials.csv")).size() == 4);

  // ibvs run --force over the mc: the same rule (its trace replaces the whole mc result).
  const RunResult run = run_ibvs("run " + q(cfg) + " -q --force --out " + q(out));
  INFO(run.out);
  REQUIRE(run.status == 0);
  CHECK_FALSE(fs::exists(out / "trials.csv"));
  CHECK_FALSE(fs::exists(out / "manifest.json"));
  CHECK(fs::exists(out / "trace.csv"));
  CHECK(fs::exists(out / "notes.txt"));
}

TEST_CASE("folder: a name of ours that is not a file, and a dangling --out link, are refused clearly", "[folder]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  fs::create_directories(d / "o" / "trace.csv");
  const RunResult r = run_ibvs("run " + q(cfg) + " -q --force --out " + q(d / "o"));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("trace.csv is not a file that ibvs wrote (a folder)"));
  CHECK(fs::is_directory(d / "o" / "trace.csv"));
  CHECK(temporaries_and_empty(d / "o").empty());

  fs::create_symlink(d / "nowhere", d / "link");
  const RunResult l = run_ibvs("mc " + q(cfg) + " --trials 2 -q --out " + q(d / "link"));
  CHECK(l.status == 2);
  CHECK_THAT(l.out, Catch::Contains("is a symbolic link to") && Catch::Contains("which does not exist"));
}

TEST_CASE("folder: merge refuses an edited shard row or an edited manifest, and resume refuses them too", "[folder][shard]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  for (const char* k : {"0", "1"})
    REQUIRE(run_ibvs("mc " + q(cfg) + " --trials 8 -q --threads 1 --shard " + std::string(k) + "/2 --out " +
                     q(d / ("s" + std::string(k))))
                .status == 0);
  // The manifest records the SHA-256 of trials.csv: compare with sha256sum, an implementation of its own.
  const json m = json::parse(read_file(d / "s1" / "manifest.json"));
  const RunResult sum = run_shell_closed("sha256sum " + q(d / "s1" / "trials.csv"));
  REQUIRE(sum.status == 0);
  CHECK(m["rows"]["sha256"] == sum.out.substr(0, 64));
  CHECK(m["rows"]["count"] == 4);
  CHECK(m["rows"]["complete"] == true);
  fs::copy(d / "s1", d / "s1edit");
  fs::copy(d / "s0", d / "s0edit");

  // A status changed: a row that still reads back to its own text.
  const std::string text = read_file(d / "s1edit" / "trials.csv");
  const auto start = text.find('\n') + 1, end = text.find('\n', start);
  const std::string row = text.substr(start, end - start);
  const std::string status = parse_csv(row)[0][2];
  const std::string edited = with_field(row, 2, status == "converged" ? "max_iterations" : "converged");
  d.write("s1edit/trials.csv", text.substr(0, start) + edited + text.substr(end));
  RunResult r = run_ibvs("merge " + q(d / "s0") + " " + q(d / "s1edit") + " --out " + q(d / "m"));
  INFO(r.out);
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("s1edit/trials.csv: its SHA-256 is") && Catch::Contains("changed after the run"));
  CHECK_FALSE(fs::exists(d / "m" / "trials.csv"));
  r = run_ibvs("mc --resume " + q(d / "s1edit"));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("changed after the run"));

  // The manifest's resolved config edited (the gain the rows were made with).
  json m0 = json::parse(read_file(d / "s0edit" / "manifest.json"));
  m0["resolved_config"]["control"]["gain"] = 0.7;
  std::ofstream(d / "s0edit" / "manifest.json", std::ios::binary) << m0.dump(2);
  r = run_ibvs("merge " + q(d / "s0edit") + " " + q(d / "s1") + " --out " + q(d / "m"));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("manifest was edited"));
  r = run_ibvs("mc --resume " + q(d / "s0edit"));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("manifest was edited"));
  CHECK_FALSE(fs::exists(d / "m" / "trials.csv"));

  REQUIRE(run_ibvs("merge " + q(d / "s0") + " " + q(d / "s1") + " --out " + q(d / "m")).status == 0);
}

TEST_CASE("folder: --resume DIR alone takes the config from the manifest, and a CONFIG given must match", "[folder][resume]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  REQUIRE(run_ibvs("mc " + q(cfg) + " --threads 2 -q --out " + q(d / "ref")).status == 0);
  fake_killed_run(d / "ref", d / "o", 5);
  RunResult r = run_ibvs("mc " + q(cfg) + " --set control.gain=1.2 --resume " + q(d / "o"));
  INFO(r.out);
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("/control/gain: 1.5 in its run, 1.2 in this command"));
  r = run_ibvs("mc " + q(cfg) + " --trials 30 --resume " + q(d / "o"));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("/monte_carlo/trials: 24 in its run, 30 in this command"));
  const std::string cmd = hint_command(r.out);
  REQUIRE(cmd.find("--resume") != std::string::npos);
  r = run_shell_closed(cmd);
  INFO(r.out);
  REQUIRE(r.status == 0);
  require_same_results(d / "ref", d / "o", false);

  // A sweep folder resumed with mc: the hint names sweep.
  const std::string sweep = "sweep " + q(cfg) + " --trials 3 --vary control.gain=1,1.5 -q";
  REQUIRE(run_ibvs(sweep + " --out " + q(d / "sref")).status == 0);
  fake_killed_run(d / "sref", d / "so", 2);
  r = run_ibvs("mc --resume " + q(d / "so"));
  CHECK(r.status == 2);
  const std::string scmd = hint_command(r.out);
  CHECK_THAT(scmd, Catch::Contains(" sweep --resume "));
  r = run_shell_closed(scmd);
  INFO(r.out);
  REQUIRE(r.status == 0);
  require_same_results(d / "sref", d / "so", true);
}

TEST_CASE("folder: SIGHUP and SIGQUIT commit the rows like SIGTERM, and ibvs run's trace", "[folder][signal]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  for (int sig : {SIGHUP, SIGQUIT}) {
    INFO("signal " << sig);
    const auto out = d / ("mc" + std::to_string(sig));
    const pid_t pid = spawn_ibvs({"mc", cfg, "--trials", "100000000", "--threads", "1", "-q", "--out", out.string()},
                                 d / "log");
    REQUIRE(wait_for([&] { return temp_rows(out) > 0; }));
    ::kill(pid, sig);
    CHECK(wait_exit(pid, std::chrono::seconds(60)) == 1);
    require_whole_prefix(read_file(out / "trials.csv"));
    CHECK(json::parse(read_file(out / "summary.json"))["partial"] == true);
    CHECK(temporaries_and_empty(out).empty());
    CHECK_THAT(read_file(d / "log"), Catch::Contains("--resume"));

    // One long trial (its error never reaches the tolerance under pixel noise): the trace so far is kept.
    const auto rdir = d / ("run" + std::to_string(sig));
    const pid_t rp = spawn_ibvs({"run", cfg, "-q", "--set", "control.max_iterations=1000000", "--set",
                                 "control.tolerance=1e-9", "--out", rdir.string()},
                                d / "rlog");
    REQUIRE(wait_for([&] {
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(rdir, ec))
        if (e.path().filename().string().rfind("trace.csv.tmp.", 0) == 0 && e.file_size(ec) > 0) return true;
      return false;
    }));
    ::kill(rp, sig);
    CHECK(wait_exit(rp, std::chrono::seconds(60)) == 1);
    INFO(read_file(d / "rlog"));
    const std::string trace = read_file(rdir / "trace.csv");
    REQUIRE(trace.size() > 0);
    CHECK(trace.back() == '\n');
    CHECK(temporaries_and_empty(rdir).empty());
  }
}

TEST_CASE("folder: exit status by class: 0 done, 2 nothing run, 1 started and not finished", "[folder][exit]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  CHECK(run_ibvs("mc " + q(cfg) + " --trials 3 -q --out " + q(d / "a")).status == 0);
  // 2: a bad command line, a bad config, a refused folder; nothing written.
  CHECK(run_ibvs("mc " + q(cfg) + " --trials abc -q --out " + q(d / "b")).status == 2);
  CHECK(run_ibvs("mc " + q(cfg) + " --set control.gain=-1 -q --out " + q(d / "b")).status == 2);
  CHECK(run_ibvs("mc -q --out " + q(d / "b")).status == 2);  // no CONFIG and no --resume
  CHECK_FALSE(fs::exists(d / "b" / "trials.csv"));
  CHECK(run_ibvs("mc " + q(cfg) + " --trials 3 -q --out " + q(d / "a")).status == 2);
  // 1: every trial failed (no possible start within the draws), said even with -q.
  const RunResult f = run_ibvs("mc " + q(cfg) + " --trials 4 -q --set monte_carlo.image_margin_px=300 "
                               "--set monte_carlo.max_redraws=1 --out " + q(d / "f"));
  INFO(f.out);
  CHECK(f.status == 1);
  CHECK_THAT(f.out, Catch::Contains("every one of the 4 trials failed"));
  CHECK(parse_csv(read_file(d / "f" / "trials.csv")).size() == 5);  // their rows are written all the same
}

namespace {

/// A tmpfs of `bytes` at dir for the test's life (root only); false when it cannot be mounted.
class SmallDisk {
 public:
  SmallDisk(const fs::path& dir, std::size_t bytes) : dir_(dir) {
    fs::create_directories(dir);
    const std::string opt = "size=" + std::to_string(bytes);
    mounted_ = ::geteuid() == 0 && ::mount("tmpfs", dir.c_str(), "tmpfs", 0, opt.c_str()) == 0;
  }
  ~SmallDisk() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }

 private:
  fs::path dir_;
  bool mounted_ = false;
};

}  // namespace

TEST_CASE("folder: a full disk keeps every finished row and the printed command finishes the run elsewhere",
          "[folder][disk]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  const std::string trials = "1500";  // about 250 kB of rows
  REQUIRE(run_ibvs("mc " + q(cfg) + " --trials " + trials + " --threads 2 -q --out " + q(d / "ref")).status == 0);
  REQUIRE(read_file(d / "ref" / "trials.csv").size() > 150000);
  SmallDisk disk(d / "disk", 96 * 1024);
  if (!disk.mounted()) {
    WARN("skipped: mounting a small tmpfs needs root (CAP_SYS_ADMIN); the full-disk case is not tested here");
    return;
  }
  const auto out = d / "disk" / "o";
  const RunResult r = run_ibvs("mc " + q(cfg) + " --trials " + trials + " --threads 2 -q --out " + q(out));
  INFO(r.out);
  CHECK(r.status == 1);  // the run started: an I/O error, not bad input
  CHECK_THAT(r.out, Catch::Contains("No space left on device") && Catch::Contains("finished rows are kept in"));
  CHECK(temp_rows(out) > 100);
  for (const auto& e : fs::directory_iterator(out)) CHECK(e.file_size() > 0);  // no empty temporaries
  const std::string cmd = hint_command(r.out);
  REQUIRE(cmd.find("--resume") != std::string::npos);
  // Resumed in place while the disk is still full: it fails again, keeps the killed run's rows as they
  // were and says how to finish.
  std::map<std::string, std::string> kept;
  for (const auto& e : fs::directory_iterator(out)) kept[e.path().filename().string()] = read_file(e.path());
  const RunResult still = run_shell_closed(cmd + " --threads 2");
  INFO(still.out);
  CHECK(still.status == 1);
  CHECK_THAT(still.out, Catch::Contains("No space left on device") && Catch::Contains("make room") &&
                            Catch::Contains("--resume"));
  for (const auto& [name, text] : kept)
    if (name.find(".tmp.") != std::string::npos) CHECK(read_file(out / name) == text);
  const RunResult again = run_shell_closed(cmd + " --threads 2 --out " + q(d / "elsewhere"));
  INFO(again.out);
  REQUIRE(again.status == 0);
  require_same_results(d / "ref", d / "elsewhere", false);
}

TEST_CASE("folder: clean, interrupted and resumed, sharded and merged runs give the same trials.csv", "[folder]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  const std::string trials = "3000";
  const std::string base = "mc " + q(cfg) + " --trials " + trials + " -q";
  REQUIRE(run_ibvs(base + " --threads 2 --out " + q(d / "clean")).status == 0);

  // Interrupted by SIGINT once rows are on disk, then resumed with the printed command.
  const auto out = d / "int";
  const pid_t pid = spawn_ibvs({"mc", cfg, "--trials", trials, "--threads", "1", "--out", out.string()}, d / "log");
  int st = 0;
  bool exited = false;
  REQUIRE(wait_for([&] { return temp_rows(out) > 0 || (exited = ::waitpid(pid, &st, WNOHANG) == pid); }));
  if (!exited) {
    ::kill(pid, SIGINT);
    CHECK(wait_exit(pid, std::chrono::seconds(60)) == 1);
    const std::string cmd = hint_command(read_file(d / "log"));
    INFO(read_file(d / "log"));
    REQUIRE(cmd.find("--resume") != std::string::npos);
    const RunResult r = run_shell_closed(cmd + " -q");
    INFO(r.out);
    REQUIRE(r.status == 0);
  } else {
    WARN("the run ended before it could be interrupted");
  }
  require_same_results(d / "clean", out, false);

  std::string dirs;
  for (const char* k : {"0", "1", "2"}) {
    REQUIRE(run_ibvs(base + " --threads 1 --shard " + std::string(k) + "/3 --out " + q(d / ("s" + std::string(k)))).status == 0);
    dirs += " " + q(d / ("s" + std::string(k)));
  }
  REQUIRE(run_ibvs("merge" + dirs + " -q --out " + q(d / "merged")).status == 0);
  require_same_results(d / "clean", d / "merged", false);
}
