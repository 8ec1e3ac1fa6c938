// --resume DIR: finishing interrupted or killed runs, driving the real binary.
#include <chrono>
#include <csignal>
#include <thread>

#include "cluster_support.hpp"
#include "support/killed_run.hpp"
#include "support/process.hpp"

using namespace ibvs::test;
using namespace ibvs::test::cluster;
using nlohmann::json;

namespace {

/// Whole data rows in the temporary trials file of a running mc (0 when none yet).
std::size_t temp_rows(const std::filesystem::path& dir) {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().filename().string().rfind("trials.csv.tmp.", 0) == 0 && e.path().extension() != ".journal") {
      const std::string t = read_file(e.path());
      const auto lines = static_cast<std::size_t>(std::count(t.begin(), t.end(), '\n'));
      return lines > 0 ? lines - 1 : 0;
    }
  return 0;
}

}  // namespace

TEST_CASE("resume: after SIGKILL mid-run, --resume ends with the files of an uninterrupted run", "[resume]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  // Long enough that rows reach the disk (flushed about once a second) before it ends.
  const std::string trials = "6000";
  REQUIRE(run_ibvs("mc " + cfg + " --trials " + trials + " --threads 2 -q --out " + q(d / "ref")).status == 0);

  const auto out = d / "o";
  const pid_t pid = spawn_ibvs({"mc", cfg, "--trials", trials, "--threads", "1", "-q", "--out", out.string()}, d / "log");
  int st = 0;
  bool exited = false;
  const auto limit = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (temp_rows(out) == 0 && std::chrono::steady_clock::now() < limit) {
    if (::waitpid(pid, &st, WNOHANG) == pid) {
      exited = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!exited) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &st, 0);
  }
  if (exited) WARN("the run ended before it could be killed; resuming a finished run instead");
  REQUIRE_FALSE((exited && WIFEXITED(st) && WEXITSTATUS(st) != 0));
  const std::size_t kept = temp_rows(out);
  INFO("rows on disk when killed: " << kept);

  const RunResult r = run_ibvs("mc " + cfg + " --trials " + trials + " --threads 2 --resume " + q(out));
  INFO(r.out);
  REQUIRE(r.status == 0);
  if (!exited) CHECK_THAT(r.out, Catch::Contains("resuming"));
  require_same_results(d / "ref", out, false);
  // Nothing of the killed run is left behind.
  for (const auto& e : std::filesystem::directory_iterator(out))
    CHECK(e.path().filename().string().find(".tmp.") == std::string::npos);
}

TEST_CASE("resume: a partial last row is dropped and only the missing trials run", "[resume]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  REQUIRE(run_ibvs("mc " + cfg + " --threads 2 -q --out " + q(d / "ref")).status == 0);
  for (std::size_t rows : {0u, 1u, 11u, 24u}) {
    INFO(rows << " rows kept");
    const auto dir = d / ("k" + std::to_string(rows));
    fake_killed_run(d / "ref", dir, rows);
    const RunResult r = run_ibvs("mc " + cfg + " --threads 2 --resume " + q(dir));
    INFO(r.out);
    REQUIRE(r.status == 0);
    CHECK_THAT(r.out, Catch::Contains(std::to_string(rows) + " of 24 trials have rows") &&
                          Catch::Contains("running the other " + std::to_string(24 - rows)));
    if (rows < 24) CHECK_THAT(r.out, Catch::Contains("partial last row dropped"));
    require_same_results(d / "ref", dir, false);
  }
}

TEST_CASE("resume: an interrupted sweep (Ctrl-C leaves trials.csv and a partial summary) is finished", "[resume]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  const std::string args = "sweep " + cfg + " --trials 6 --vary noise.pixel_sigma=0,1.5 --vary estimator.relative_error=0.1,0.5 -q";
  REQUIRE(run_ibvs(args + " --out " + q(d / "ref")).status == 0);
  const auto dir = d / "o";
  std::filesystem::create_directories(dir);
  const std::string rows = cut_rows(read_file(d / "ref" / "trials.csv"), 9, 0);  // whole rows only
  d.write("o/trials.csv", rows);
  write_manifest_json(dir, with_rows(d / "ref", rows, 9, false));
  const RunResult r = run_ibvs(args + " --resume " + q(dir));
  INFO(r.out);
  REQUIRE(r.status == 0);
  require_same_results(d / "ref", dir, true);
}

TEST_CASE("resume: refuses a folder of another config, or one that does not say its config", "[resume]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  REQUIRE(run_ibvs("mc " + cfg + " --threads 2 -q --out " + q(d / "ref")).status == 0);
  fake_killed_run(d / "ref", d / "o", 5);
  const std::string before = read_file(d / "o" / "trials.csv.tmp.99999");

  RunResult r = run_ibvs("mc " + cfg + " --set control.gain=1.2 --resume " + q(d / "o"));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("another config (/control/gain: 1.5 in its run, 1.2 in this command)") &&
                        Catch::Contains("refusing"));
  r = run_ibvs("mc " + cfg + " --trials 30 --resume " + q(d / "o"));  // more trials is another config too
  CHECK(r.status == 2);
  r = run_ibvs("sweep " + cfg + " --vary control.gain=1,2 --resume " + q(d / "o"));
  CHECK(r.status == 2);
  CHECK(read_file(d / "o" / "trials.csv.tmp.99999") == before);  // nothing lost
  CHECK_FALSE(std::filesystem::exists(d / "o" / "trials.csv"));

  std::filesystem::remove(d / "o" / "manifest.json");
  r = run_ibvs("mc " + cfg + " --resume " + q(d / "o"));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("there is no manifest.json"));
}

TEST_CASE("resume: a failed shard is finished in place and then merges", "[resume][shard]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  REQUIRE(run_ibvs("mc " + cfg + " --threads 2 -q --out " + q(d / "ref")).status == 0);
  for (const char* k : {"0", "1"})
    REQUIRE(run_ibvs("mc " + cfg + " -q --threads 2 --shard " + std::string(k) + "/2 --out " + q(d / ("s" + std::string(k)))).status == 0);
  // Shard 1 was killed after 4 of its 12 rows.
  const std::string text = read_file(d / "s1" / "trials.csv");
  std::filesystem::remove(d / "s1" / "trials.csv");
  d.write("s1/trials.csv.tmp.4242", cut_rows(text, 4, 30));
  d.write("s1/trials.csv.tmp.4242.journal", journal_of(cut_rows(text, 4, 30)));
  RunResult r = run_ibvs("mc " + cfg + " --shard 0/2 --resume " + q(d / "s1"));  // not the shard it holds
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("holds shard 1/2"));
  r = run_ibvs("mc " + cfg + " --threads 2 --resume " + q(d / "s1"));  // the manifest says which shard
  INFO(r.out);
  REQUIRE(r.status == 0);
  CHECK(read_file(d / "s1" / "trials.csv") == text);
  REQUIRE(run_ibvs("merge " + q(d / "s0") + " " + q(d / "s1") + " --out " + q(d / "m")).status == 0);
  require_same_results(d / "ref", d / "m", false);
}

TEST_CASE("resume: rows with status interrupted (a second Ctrl-C) are run again", "[resume]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  REQUIRE(run_ibvs("mc " + cfg + " --threads 2 -q --out " + q(d / "ref")).status == 0);
  std::string text = read_file(d / "ref" / "trials.csv");
  // Trials 3 and 4 stopped mid-run: the same row with status interrupted.
  for (const char* trial : {"\n3,", "\n4,"}) {
    const auto at = text.find(trial);
    REQUIRE(at != std::string::npos);
    const auto status = text.find(',', text.find(',', at + 1) + 1) + 1;  // third field
    const auto end = text.find(',', status);
    text.replace(status, end - status, "interrupted");
  }
  std::filesystem::create_directories(d / "o");
  d.write("o/trials.csv", text);
  write_manifest_json(d / "o", with_rows(d / "ref", text, 24, false));
  const RunResult r = run_ibvs("mc " + cfg + " --threads 2 --resume " + q(d / "o"));
  INFO(r.out);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("22 of 24 trials have rows") && Catch::Contains("running the other 2"));
  require_same_results(d / "ref", d / "o", false);
}
