// A hostile or careless user against the result folder's rules, the digests
// and the files read back (docs/results.md), through the real binary: every
// case asserts the exit class, the message and the bytes left on disk.
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <map>
#include <set>
#include <thread>

#include "cluster_support.hpp"
#include "ibvs/platform/threads.hpp"
#include "support/killed_run.hpp"
#include "support/process.hpp"

using namespace ibvs::test;
using namespace ibvs::test::cluster;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

/// Every regular file under dir (relative name -> bytes).
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (fs::is_regular_file(fs::symlink_status(e.path())))
      files[fs::relative(e.path(), dir).string()] = read_file(e.path());
  return files;
}

/// A long mc into `out`, running in the background until it holds its folder.
pid_t start_long_mc(const TempDir& d, const std::string& cfg, const fs::path& out) {
  const pid_t pid = spawn_ibvs({"mc", cfg, "--trials", "100000000", "--threads", "1", "-q", "--out", out.string()},
                               d / "long.log");
  REQUIRE(wait_for([&] { return fs::exists(out / ".ibvs.lock") && fs::exists(out / "manifest.json"); }));
  return pid;
}

void stop(pid_t pid) {
  ::kill(pid, SIGKILL);
  (void)wait_exit(pid, std::chrono::seconds(30));
}

void no_crash(const RunResult& r) {
  CHECK_THAT(r.out, !Catch::Contains("terminate") && !Catch::Contains("what()") && !Catch::Contains("std::"));
}

}  // namespace

TEST_CASE("hostile folders: --force removes exactly the files the plan names, not look-alikes", "[hostile][folder]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  const auto out = d / "o";
  REQUIRE(run_ibvs("mc " + q(cfg) + " --trials 3 --traces -q --out " + q(out)).status == 0);
  REQUIRE(fs::exists(out / "traces" / "trial_00002.csv"));
  // Names that only look like ibvs's: not trial indices of the plan, not a pid after .tmp.
  const std::vector<std::string> mine = {"traces/trial_abc.csv",      "traces/trial_.csv",
                                         "traces/trial_-1.csv",       "traces/cell_x_trial_y.csv",
                                         "traces/trial_00003.csv",    "traces/trial_2.csv",
                                         "traces/trial_000002.csv",   "traces/cell_000_trial_00000.csv",
                                         "trials.csv.tmp.abc",        "summary.json.tmp.12x",
                                         "run.json.tmp.",             "traces/trial_00001.csv.tmp.x"};
  for (const auto& f : mine) d.write("o/" + f, "user data " + f);
  const RunResult r = run_ibvs("mc " + q(cfg) + " --trials 2 -q --force --out " + q(out));
  INFO(r.out);
  REQUIRE(r.status == 0);
  for (const auto& f : mine) CHECK(read_file(out / f) == "user data " + f);
  // The plan's own traces (trials 0-2 of the earlier run) were removed with its results.
  for (const char* t : {"trial_00000.csv", "trial_00001.csv", "trial_00002.csv"}) CHECK_FALSE(fs::exists(out / "traces" / t));
  CHECK(parse_csv(read_file(out / "trials.csv")).size() == 3);
}

TEST_CASE("hostile folders: temporaries that are not empty are kept without --force and named", "[hostile][folder]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  const auto out = d / "o";
  REQUIRE(run_ibvs("mc " + q(cfg) + " --trials 2 -q --out " + q(out)).status == 0);
  for (const char* t : {"summary.json.tmp.55", "manifest.json.tmp.77", "run.json.tmp.5", "trace.csv.tmp.4242"}) {
    INFO(t);
    d.write(std::string("o/") + t, "something of value");
    const auto before = snapshot(out);
    const RunResult r = run_ibvs("run " + q(cfg) + " -q --out " + q(out));
    INFO(r.out);
    CHECK(r.status == 2);
    CHECK_THAT(r.out, Catch::Contains("not empty") && Catch::Contains(t) && Catch::Contains("remove them by hand") &&
                          Catch::Contains("--out"));
    CHECK(snapshot(out) == before);
    fs::remove(out / t);
  }
  // Empty temporaries of a failed write hold nothing: removed, the refusal is for the earlier result.
  d.write("o/summary.json.tmp.56", "");
  const RunResult r = run_ibvs("run " + q(cfg) + " -q --out " + q(out));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("holds the results of an earlier run"));
  CHECK_FALSE(fs::exists(out / "summary.json.tmp.56"));
  // --force removes the kept temporary with the result.
  d.write("o/trace.csv.tmp.4242", "partial trace");
  REQUIRE(run_ibvs("run " + q(cfg) + " -q --force --out " + q(out)).status == 0);
  CHECK_FALSE(fs::exists(out / "trace.csv.tmp.4242"));
}

TEST_CASE("hostile folders: a trace that cannot be written stops the run, rows kept, exit 1", "[hostile][folder]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  const auto out = d / "o";
  fs::create_directories(out / "traces" / "trial_00007.csv");  // a folder where trial 7's trace goes
  const RunResult r = run_ibvs("mc " + q(cfg) + " --threads 1 --traces -q --out " + q(out));
  INFO(r.out);
  CHECK(r.status == 1);
  CHECK_THAT(r.out, Catch::Contains("trial_00007.csv") && Catch::Contains("finished rows are kept") &&
                        Catch::Contains("--resume"));
  CHECK(fs::is_directory(out / "traces" / "trial_00007.csv"));
  CHECK_FALSE(fs::exists(out / "trials.csv"));
  CHECK(fs::exists(out / "traces" / "trial_00006.csv"));
}

TEST_CASE("hostile folders: a result folder inside a running study's folder is refused", "[hostile][folder]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  const auto study = d / "study";
  const pid_t pid = start_long_mc(d, cfg, study);
  const RunResult r = run_ibvs("run " + q(cfg) + " -q --out " + q(study / "replay"));
  const RunResult deeper = run_ibvs("mc " + q(cfg) + " --trials 2 -q --out " + q(study / "a" / "b"));
  stop(pid);
  INFO(r.out);
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("inside") && Catch::Contains("running ibvs run (pid " + std::to_string(pid)));
  CHECK_FALSE(fs::exists(study / "replay"));
  CHECK(deeper.status == 2);
  CHECK_FALSE(fs::exists(study / "a"));
  // Once it has ended, a folder beside its files is fine.
  CHECK(run_ibvs("run " + q(cfg) + " -q --out " + q(study / "replay")).status == 0);
}

TEST_CASE("hostile folders: traces/ or .ibvs.lock as a link is refused and its target untouched", "[hostile][folder]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  fs::create_directories(d / "precious" / "traces");
  d.write("precious/traces/trial_00000.csv", "precious");
  d.write("precious/pidfile", "precious too");
  fs::create_directories(d / "o");
  fs::create_directory_symlink(d / "precious" / "traces", d / "o" / "traces");
  for (const char* extra : {" --traces", "", " --traces --force"}) {
    INFO(extra);
    const RunResult r = run_ibvs("mc " + q(cfg) + " --trials 2 -q --out " + q(d / "o") + extra);
    INFO(r.out);
    CHECK(r.status == 2);
    CHECK_THAT(r.out, Catch::Contains("traces is a symbolic link"));
  }
  CHECK(read_file(d / "precious" / "traces" / "trial_00000.csv") == "precious");
  CHECK_FALSE(fs::exists(d / "o" / "trials.csv"));

  fs::create_directories(d / "l");
  fs::create_symlink(d / "precious" / "pidfile", d / "l" / ".ibvs.lock");
  const RunResult r = run_ibvs("run " + q(cfg) + " -q --out " + q(d / "l"));
  INFO(r.out);
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains(".ibvs.lock is a symbolic link"));
  CHECK(read_file(d / "precious" / "pidfile") == "precious too");
  CHECK_FALSE(fs::exists(d / "l" / "trace.csv"));
}

TEST_CASE("hostile folders: an edited row of a killed run is refused by resume, naming its line", "[hostile][resume]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  REQUIRE(run_ibvs("mc " + q(cfg) + " --threads 2 -q --out " + q(d / "ref")).status == 0);
  fake_killed_run(d / "ref", d / "k", 12);
  std::string text = read_file(d / "k" / "trials.csv.tmp.99999");
  // Row 6 (line 7, trial 5): its seed 3 -> 4, a row that still parses and reads back to its own text.
  std::size_t at = 0;
  for (int i = 0; i < 6; ++i) at = text.find('\n', at) + 1;
  REQUIRE(text.substr(at, 4) == "5,3,");
  text[at + 2] = '4';
  d.write("k/trials.csv.tmp.99999", text);
  const auto before = snapshot(d / "k");
  for (const std::string& out : std::vector<std::string>{"", " --out " + q(d / "o")}) {
    const RunResult r = run_ibvs("mc --resume " + q(d / "k") + out);
    INFO(r.out);
    CHECK(r.status == 2);
    CHECK_THAT(r.out, Catch::Contains("trials.csv.tmp.99999: line 7: the row is not what the run wrote"));
    CHECK(snapshot(d / "k") == before);
    CHECK_FALSE(fs::exists(d / "o"));
  }
  // A status edited the same way, and a row removed: refused too.
  text = read_file(d / "ref" / "trials.csv");
  const std::string cut = cut_rows(text, 12, 0);
  std::string removed = cut;
  const std::size_t r3 = [&] { std::size_t a = 0; for (int i = 0; i < 4; ++i) a = removed.find('\n', a) + 1; return a; }();
  removed.erase(r3, removed.find('\n', r3) + 1 - r3);
  d.write("k/trials.csv.tmp.99999", removed);
  d.write("k/trials.csv.tmp.99999.journal", journal_of(cut));
  RunResult r = run_ibvs("mc --resume " + q(d / "k"));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("line 5: the row is not what the run wrote"));
  // No journal: nothing vouches for the rows.
  fs::remove(d / "k" / "trials.csv.tmp.99999.journal");
  r = run_ibvs("mc --resume " + q(d / "k"));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("no journal") && Catch::Contains("vouches"));
}

TEST_CASE("hostile folders: rows past the journal's last entry are run again, the rest kept", "[hostile][resume]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  REQUIRE(run_ibvs("mc " + q(cfg) + " --threads 2 -q --out " + q(d / "ref")).status == 0);
  // 15 rows on disk, the journal covers 9 (the run was killed between two syncs).
  fake_killed_run(d / "ref", d / "k", 15, 9);
  // Rows past the journal may hold anything: they are never passed on.
  std::string text = read_file(d / "k" / "trials.csv.tmp.99999");
  const std::size_t tail = text.rfind("\n", text.size() - 20);
  text.replace(tail + 1, 5, "garbage");
  d.write("k/trials.csv.tmp.99999", text);
  const RunResult r = run_ibvs("mc --resume " + q(d / "k"));
  INFO(r.out);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("9 of 24 trials have rows") && Catch::Contains("6 rows past the journal"));
  require_same_results(d / "ref", d / "k", false);
  for (const auto& e : fs::directory_iterator(d / "k")) CHECK(e.path().filename().string().find(".tmp.") == std::string::npos);
}

TEST_CASE("hostile folders: a real SIGKILL leaves a journal that certifies only synced rows", "[hostile][resume]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  const auto out = d / "o";
  const pid_t pid = spawn_ibvs({"mc", cfg, "--trials", "200000", "--threads", "1", "-q", "--out", out.string()}, d / "log");
  // Wait for the first checkpoint (about a second of rows), then kill.
  const auto journal = [&]() -> fs::path {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(out, ec))
      if (e.path().filename().string().ends_with(".journal")) return e.path();
    return {};
  };
  REQUIRE(wait_for([&] { const auto j = journal(); return !j.empty() && fs::file_size(j) > 100; }));
  ::kill(pid, SIGKILL);
  (void)wait_exit(pid, std::chrono::seconds(30));
  const fs::path j = journal();
  const fs::path rows = j.parent_path() / j.stem();
  const std::string text = read_file(rows), jtext = read_file(j);
  const auto entries = static_cast<std::size_t>(std::count(jtext.begin(), jtext.end(), '\n')) - 1;
  INFO(entries << " journal entries");
  REQUIRE(entries > 0);
  // Each entry is the digest of the file up to that row, recomputed here.
  CHECK(journal_of(text, entries) == jtext.substr(0, journal_of(text, entries).size()));
}

TEST_CASE("hostile folders: merge refuses a shard manifest with any field edited", "[hostile][shard]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  for (const char* k : {"0", "1"})
    REQUIRE(run_ibvs("mc " + q(cfg) + " --trials 8 -q --threads 1 --shard " + std::string(k) + "/2 --out " +
                     q(d / ("s" + std::string(k))))
                .status == 0);
  const json m = json::parse(read_file(d / "s1" / "manifest.json"));
  const std::vector<std::pair<std::string, std::function<void(json&)>>> edits = {
      {"/rows/count", [](json& x) { x["rows"]["count"] = 3; }},
      {"/rows/complete", [](json& x) { x["rows"]["complete"] = false; }},
      {"/jobs_total", [](json& x) { x["jobs_total"] = 6; }},
      {"/trials/0/first", [](json& x) { x["trials"][0]["first"] = 0; }},
  };
  for (const auto& [what, edit] : edits) {
    INFO(what);
    json e = m;
    edit(e);
    REQUIRE(e != m);
    fs::remove_all(d / "s1e");
    fs::copy(d / "s1", d / "s1e");
    write_manifest_json(d / "s1e", e);  // the seal left as it was
    RunResult r = run_ibvs("merge " + q(d / "s0") + " " + q(d / "s1e") + " --out " + q(d / "m"));
    INFO(r.out);
    CHECK(r.status == 2);
    CHECK_THAT(r.out, Catch::Contains("s1e/manifest.json") && Catch::Contains("edited"));
    CHECK_FALSE(fs::exists(d / "m"));
    // Re-sealed by hand: the field itself is still checked (against the plan or the rows).
    write_manifest_json(d / "s1e", sealed(e));
    r = run_ibvs("merge " + q(d / "s0") + " " + q(d / "s1e") + " --out " + q(d / "m"));
    INFO(r.out);
    CHECK(r.status == 2);
    CHECK_FALSE(fs::exists(d / "m" / "trials.csv"));
  }
  REQUIRE(run_ibvs("merge " + q(d / "s0") + " " + q(d / "s1") + " --out " + q(d / "m")).status == 0);
}

TEST_CASE("hostile folders: merge names the differing key of two seeds and a shard still running", "[hostile][shard]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  REQUIRE(run_ibvs("mc " + q(cfg) + " --trials 8 -q --shard 0/2 --out " + q(d / "s0")).status == 0);
  REQUIRE(run_ibvs("mc " + q(cfg) + " --trials 8 -q --set seed=4 --shard 1/2 --out " + q(d / "s1")).status == 0);
  RunResult r = run_ibvs("merge " + q(d / "s0") + " " + q(d / "s1") + " --out " + q(d / "m"));
  INFO(r.out);
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("/seed: 4 in") && Catch::Contains("3 in"));

  const pid_t pid = spawn_ibvs({"mc", cfg, "--trials", "100000000", "--threads", "1", "-q", "--shard", "1/2", "--out",
                                (d / "s1r").string()},
                               d / "log");
  REQUIRE(wait_for([&] { return fs::exists(d / "s1r" / "manifest.json"); }));
  r = run_ibvs("merge " + q(d / "s0") + " " + q(d / "s1r") + " --out " + q(d / "m"));
  stop(pid);
  INFO(r.out);
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("still running") && Catch::Contains(std::to_string(pid)));
}

TEST_CASE("hostile folders: a killed --traces run resumed without --traces finishes its traces", "[hostile][resume]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  REQUIRE(run_ibvs("mc " + q(cfg) + " --threads 2 --traces -q --out " + q(d / "ref")).status == 0);
  // Killed after 10 rows: traces 0-9 committed, trial 10's partial, trial 11's committed without its row.
  fake_killed_run(d / "ref", d / "k", 10);
  json m = json::parse(read_file(d / "k" / "manifest.json"));
  REQUIRE(m["traces"] == true);
  fs::create_directories(d / "k" / "traces");
  for (int t = 0; t < 12; ++t) {
    const std::string name = fmt::format("trial_{:05}.csv", t);
    if (t == 10) d.write("k/traces/" + name + ".tmp.99999", read_file(d / "ref" / "traces" / name).substr(0, 300));
    else fs::copy_file(d / "ref" / "traces" / name, d / "k" / "traces" / name);
  }
  const RunResult r = run_ibvs("mc --resume " + q(d / "k"));
  INFO(r.out);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("with their traces"));
  require_same_results(d / "ref", d / "k", false);
  CHECK(snapshot(d / "k" / "traces") == snapshot(d / "ref" / "traces"));
  // --traces on a resume of a run without traces would leave them partial: refused.
  REQUIRE(run_ibvs("mc " + q(cfg) + " --threads 2 -q --out " + q(d / "plain")).status == 0);
  fake_killed_run(d / "plain", d / "k2", 5);
  const RunResult t = run_ibvs("mc --resume " + q(d / "k2") + " --traces");
  CHECK(t.status == 2);
  CHECK_THAT(t.out, Catch::Contains("wrote no traces"));
}

TEST_CASE("hostile folders: links, FIFOs and endless files as results are refused at once", "[hostile][show]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  REQUIRE(run_ibvs("mc " + q(cfg) + " --trials 4 -q --shard 0/2 --out " + q(d / "s0")).status == 0);
  REQUIRE(run_ibvs("mc " + q(cfg) + " --trials 4 -q --shard 1/2 --out " + q(d / "s1")).status == 0);
  REQUIRE(run_ibvs("mc " + q(cfg) + " --trials 4 -q --out " + q(d / "mc")).status == 0);
  // trials.csv a link to an endless device, then a FIFO: every reader refuses at once (the test would hang otherwise).
  for (const char* kind : {"link", "fifo"}) {
    INFO(kind);
    for (const auto* dir : {"s1", "mc"}) {
      fs::rename(d / dir / "trials.csv", d / dir / "trials.keep");
      if (kind[0] == 'l') fs::create_symlink("/dev/zero", d / dir / "trials.csv");
      else REQUIRE(::mkfifo((d / dir / "trials.csv").c_str(), 0644) == 0);
    }
    RunResult r = run_ibvs("merge " + q(d / "s0") + " " + q(d / "s1") + " --out " + q(d / "m"));
    INFO(r.out);
    CHECK(r.status == 2);
    CHECK_THAT(r.out, Catch::Contains("s1/trials.csv is a") && Catch::Contains("not a regular file"));
    r = run_ibvs("show " + q(d / "mc"));
    INFO(r.out);
    CHECK(r.status == 2);
    CHECK_THAT(r.out, Catch::Contains("mc/trials.csv is a"));
    no_crash(r);
    for (const auto* dir : {"s1", "mc"}) {
      fs::remove(d / dir / "trials.csv");
      fs::rename(d / dir / "trials.keep", d / dir / "trials.csv");
    }
  }
  // As a killed run's rows: resume refuses it.
  fake_killed_run(d / "mc", d / "k", 2, std::string::npos, "trials.csv.tmp.77");
  fs::remove(d / "k" / "trials.csv.tmp.77");
  fs::create_symlink("/dev/zero", d / "k" / "trials.csv.tmp.77");
  const RunResult r = run_ibvs("mc --resume " + q(d / "k"));
  INFO(r.out);
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("trials.csv.tmp.77 is a symbolic link"));
}

TEST_CASE("hostile folders: show reads lines with a bound and says when rows fail their digest", "[hostile][show]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  REQUIRE(run_ibvs("mc " + q(cfg) + " --trials 6 -q --out " + q(d / "mc")).status == 0);
  const std::string text = read_file(d / "mc" / "trials.csv");
  // A header, then 8 MiB without a newline: refused after the bound, not read whole.
  d.write("mc/trials.csv", text.substr(0, text.find('\n') + 1) + std::string(8u << 20, '7'));
  RunResult r = run_ibvs("show " + q(d / "mc"));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("longer than 1048576 bytes"));
  // Truncated, then padded: the summary is printed and the digest's verdict after it.
  d.write("mc/trials.csv", cut_rows(text, 3, 0));
  r = run_ibvs("show " + q(d / "mc"));
  INFO(r.out);
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("3 of 6") && Catch::Contains("changed after the run"));
  d.write("mc/trials.csv", text + cut_rows(text, 3, 0).substr(text.find('\n') + 1));
  r = run_ibvs("show " + q(d / "mc"));
  INFO(r.out);
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("cannot be vouched for"));
  d.write("mc/trials.csv", text);
  CHECK(run_ibvs("show " + q(d / "mc")).status == 0);
}

TEST_CASE("hostile folders: --out '', --out / and a foreign non-empty folder are refused", "[hostile][folder]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  for (const char* cmd : {"run", "mc", "sweep"}) {
    INFO(cmd);
    const std::string extra = std::string(cmd) == "sweep" ? " --vary control.gain=1,2 --trials 2" : "";
    RunResult r = run_ibvs(std::string(cmd) + " " + q(cfg) + extra + " -q --out ''");
    CHECK(r.status == 2);
    CHECK_THAT(r.out, Catch::Contains("--out") && Catch::Contains("empty folder name"));
    CHECK_FALSE(fs::exists("results/small-mc"));
    fs::create_directories(d / "foreign");
    d.write("foreign/paper.tex", "mine");
    r = run_ibvs(std::string(cmd) + " " + q(cfg) + extra + " -q --force --out " + q(d / "foreign"));
    CHECK(r.status == 2);
    CHECK_THAT(r.out, Catch::Contains("is not empty and holds no ibvs result"));
    CHECK(snapshot(d / "foreign") == std::map<std::string, std::string>{{"paper.tex", "mine"}});
  }
  const bool lock_before = fs::exists("/.ibvs.lock");
  const RunResult r = run_ibvs("run " + q(cfg) + " -q --out /");
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("/ is not empty and holds no ibvs result"));
  CHECK(fs::exists("/.ibvs.lock") == lock_before);
  CHECK_FALSE(fs::exists("/trace.csv"));
}

TEST_CASE("hostile folders: the thread count is capped whatever asks for it", "[hostile][threads]") {
  CHECK(ibvs::platform::thread_count(5000) == ibvs::platform::kMaxThreads);
  CHECK(ibvs::platform::thread_count(3) == 3);
  const int before = omp_get_max_threads();
  omp_set_num_threads(5000);  // what OMP_NUM_THREADS=5000 sets
  CHECK(ibvs::platform::thread_count(0) == ibvs::platform::kMaxThreads);
  omp_set_num_threads(before);
  CHECK(ibvs::platform::thread_count(0) == std::min(before, ibvs::platform::kMaxThreads));
}
