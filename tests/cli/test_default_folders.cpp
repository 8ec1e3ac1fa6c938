// Default output folders (docs/results.md, "Default folders"), through the
// real binary: a run, an mc, a sweep and each --set variant of one config
// never share a folder; a replayed trial lands beside its study and leaves
// the study's files as they were; a refusal names a free folder that works.
#include <algorithm>
#include <map>

#include "cluster_support.hpp"

using namespace ibvs::test;
using namespace ibvs::test::cluster;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

/// `ibvs ARGS` run from inside `dir` (where the default results/ folder goes).
RunResult ibvs_in(const fs::path& dir, const std::string& args) {
  return run_shell("cd " + q(dir) + " && " + q(std::string(IBVS_BINARY)) + " " + args + " </dev/null");
}

std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = read_file(e.path());
  return files;
}

/// The trials.csv row of trial k, as fields.
std::vector<std::string> trial_row(const fs::path& dir, int k) {
  const auto rows = parse_csv(read_file(dir / "trials.csv"));
  for (const auto& r : rows)
    if (!r.empty() && r[0] == std::to_string(k)) return r;
  FAIL("trial " << k << " not in " << dir);
  return {};
}

}  // namespace

TEST_CASE("default folders: run, mc, sweep and --set variants of one config never collide", "[folder][defaults]") {
  TempDir d;
  d.write("c.json", kSmallMcConfig);
  const std::vector<std::pair<std::string, std::string>> runs = {
      {"run c.json -q", "results/c/run"},
      {"mc c.json -q --trials 6", "results/c/mc+trials=6"},
      {"mc c.json -q --trials 6 --set control.gain=1.2", "results/c/mc+control.gain=1.2+trials=6"},
      {"sweep c.json -q --trials 2 --vary noise.pixel_sigma=0,1", "results/c/sweep+noise.pixel_sigma=0,1+trials=2"},
      {"run c.json -q --set control.gain=1.2", "results/c/run+control.gain=1.2"},
      {"mc c.json -q --trials 6 --shard 1/2", "results/c/mc+trials=6+shard=1-2"},
  };
  for (const auto& [args, folder] : runs) {
    INFO(args);
    const RunResult r = ibvs_in(d.path(), args);
    INFO(r.out);
    CHECK(r.status == 0);
    CHECK((fs::exists(d / folder / "run.json") || fs::exists(d / folder / "trials.csv")));
  }
  // Values that are no file name are made one; a long list of changes becomes a digest.
  CHECK(ibvs_in(d.path(), "run c.json -q --set 'estimator={\"type\":\"true\"}'").status == 0);
  CHECK(fs::exists(d / "results/c/run+estimator=__type___true__/run.json"));
  std::string many;
  for (int i = 0; i < 8; ++i) many += " --set control.gain=1." + std::to_string(i);
  CHECK(ibvs_in(d.path(), "run c.json -q" + many).status == 0);
  std::size_t digests = 0;
  for (const auto& e : fs::directory_iterator(d / "results/c"))
    digests += e.path().filename().string().starts_with("run+set-") ? 1 : 0;
  CHECK(digests == 1);
}

TEST_CASE("default folders: a replayed trial lands beside its study and is that trial", "[folder][defaults]") {
  TempDir d;
  d.write("c.json", kSmallMcConfig);
  REQUIRE(ibvs_in(d.path(), "mc c.json -q").status == 0);
  const fs::path study = d / "results/c/mc";
  const auto before = snapshot(study);
  const RunResult r = ibvs_in(d.path(), "run c.json -q --trial 5");
  INFO(r.out);
  REQUIRE(r.status == 0);
  const json run = json::parse(read_file(study / "trial_00005" / "run.json"));
  CHECK(run["trial"] == 5);
  // The same trial: its status and iteration count are those of trials.csv's row (columns trial, seed, status, iterations).
  const auto row = trial_row(study, 5);
  CHECK(run["status"] == row[2]);
  CHECK(std::to_string(run["iterations"].get<int>()) == row[3]);
  // The study's own files are as they were, and it is still a study a resume or show reads.
  auto after = snapshot(study);
  for (auto it = after.begin(); it != after.end();) it = it->first.starts_with("trial_00005/") ? after.erase(it) : std::next(it);
  CHECK(after == before);
  CHECK(ibvs_in(d.path(), "show results/c/mc").status == 0);
  CHECK(ibvs_in(d.path(), "mc --resume results/c/mc -q").status == 0);
  // --force on the study keeps the replay (not a file of the study's).
  CHECK(ibvs_in(d.path(), "mc c.json -q --force").status == 0);
  CHECK(fs::exists(study / "trial_00005" / "trace.csv"));
}

TEST_CASE("default folders: --study DIR replays trial K of any mc or sweep cell into DIR", "[folder][defaults]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  REQUIRE(run_ibvs("mc " + q(cfg) + " -q --trials 8 --out " + q(d / "m")).status == 0);
  const auto before = snapshot(d / "m");
  RunResult r = run_ibvs("run --study " + q(d / "m") + " --trial 7 -q");
  INFO(r.out);
  REQUIRE(r.status == 0);
  const json run = json::parse(read_file(d / "m" / "trial_00007" / "run.json"));
  CHECK(std::to_string(run["iterations"].get<int>()) == trial_row(d / "m", 7)[3]);
  CHECK(run["resolved_config"]["control"]["gain"] == 1.5);
  auto after = snapshot(d / "m");
  for (auto it = after.begin(); it != after.end();) it = it->first.starts_with("trial_00007/") ? after.erase(it) : std::next(it);
  CHECK(after == before);
  r = run_ibvs("run --study " + q(d / "m") + " --trial 8 -q");
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("--trial 8") && Catch::Contains("trials 0 to 7"));
  r = run_ibvs("run " + q(cfg) + " --study " + q(d / "m") + " --trial 1 -q");
  CHECK(r.status == 2);

  // A sweep cell: cell 1 of noise.pixel_sigma=0,1 is the config with pixel_sigma 1.
  REQUIRE(run_ibvs("sweep " + q(cfg) + " -q --trials 3 --vary noise.pixel_sigma=0,1 --out " + q(d / "s")).status == 0);
  r = run_ibvs("run --study " + q(d / "s") + " --trial 2 -q");
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("is a sweep: give --cell C"));
  r = run_ibvs("run --study " + q(d / "s") + " --cell 1 --trial 2 -q");
  INFO(r.out);
  REQUIRE(r.status == 0);
  const json cell = json::parse(read_file(d / "s" / "cell_001_trial_00002" / "run.json"));
  CHECK(cell["resolved_config"]["noise"]["pixel_sigma"] == 1);
  const auto rows = parse_csv(read_file(d / "s" / "trials.csv"));
  const auto col = [&](const std::string& name) {
    const auto it = std::find(rows[0].begin(), rows[0].end(), name);
    REQUIRE(it != rows[0].end());
    return static_cast<std::size_t>(it - rows[0].begin());
  };
  const std::size_t c = col("cell"), t = col("trial"), it = col("iterations");
  bool found = false;
  for (const auto& row : rows)
    if (row.size() > c && row[c] == "1" && row[t] == "2") {
      found = true;
      CHECK(std::to_string(cell["iterations"].get<int>()) == row[it]);
    }
  CHECK(found);
}

TEST_CASE("default folders: a refused rerun names a free folder, and that folder works", "[folder][defaults]") {
  TempDir d;
  d.write("c.json", kSmallMcConfig);
  REQUIRE(ibvs_in(d.path(), "mc c.json -q").status == 0);
  const RunResult again = ibvs_in(d.path(), "mc c.json -q");
  INFO(again.out);
  CHECK(again.status == 2);
  CHECK_THAT(again.out, Catch::Contains("--out results/c/mc-2") && !Catch::Contains("--force"));
  const RunResult there = ibvs_in(d.path(), "mc c.json -q --out results/c/mc-2");
  CHECK(there.status == 0);
  CHECK(read_file(d / "results/c/mc/trials.csv") == read_file(d / "results/c/mc-2/trials.csv"));
}
