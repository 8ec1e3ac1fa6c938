// --shard K/N and ibvs merge, driving the real binary.
#include <algorithm>
#include <set>

#include "cluster_support.hpp"
#include "support/killed_run.hpp"

using namespace ibvs::test;
using namespace ibvs::test::cluster;
using nlohmann::json;

namespace {

/// The trial column (and cell column when given) of a trials.csv.
std::vector<std::pair<std::uint64_t, std::uint64_t>> jobs_of(const std::filesystem::path& trials, bool sweep) {
  const auto t = parse_csv(read_file(trials));
  std::vector<std::pair<std::uint64_t, std::uint64_t>> out;
  for (std::size_t i = 1; i < t.size(); ++i)
    out.emplace_back(sweep ? std::stoull(t[i].back()) : 0, std::stoull(t[i][0]));
  return out;
}

}  // namespace

TEST_CASE("shard: mc shards hold trials k mod N and merge into the unsharded run", "[shard]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  REQUIRE(run_ibvs("mc " + cfg + " --threads 2 -q --out " + q(d / "ref")).status == 0);
  std::set<std::uint64_t> seen;
  for (int k = 0; k < 3; ++k) {
    const auto dir = d / ("s" + std::to_string(k));
    const RunResult r = run_ibvs("mc " + cfg + " --threads 2 --shard " + std::to_string(k) + "/3 --out " + q(dir));
    INFO(r.out);
    REQUIRE(r.status == 0);
    // The documented partition: position p = trial (one cell) in shard p mod 3, in order.
    const auto jobs = jobs_of(dir / "trials.csv", false);
    REQUIRE(jobs.size() == 8);
    for (std::size_t i = 0; i < jobs.size(); ++i) CHECK(jobs[i].second == 3 * i + static_cast<std::uint64_t>(k));
    for (const auto& j : jobs) seen.insert(j.second);
    const json m = json::parse(read_file(dir / "manifest.json"));
    CHECK(m["shard"]["index"] == k);
    CHECK(m["shard"]["count"] == 3);
    CHECK(m["trials"][0]["first"] == k);
    CHECK(m["trials"][0]["step"] == 3);
    CHECK(m["trials"][0]["count"] == 8);
    CHECK(m["config_hash"] == json::parse(read_file(d / "ref" / "summary.json"))["config_hash"]);
  }
  CHECK(seen.size() == 24);
  // In any order of the folders.
  const RunResult r = run_ibvs("merge " + q(d / "s2") + " " + q(d / "s0") + " " + q(d / "s1") + " --out " + q(d / "m"));
  INFO(r.out);
  REQUIRE(r.status == 0);
  require_same_results(d / "ref", d / "m", false);
}

TEST_CASE("shard: sweep shards deal the jobs of all cells round-robin and merge into the unsharded sweep", "[shard]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  const std::string args = "sweep " + cfg + " --trials 7 --vary noise.pixel_sigma=0,1.5 --vary control.gain=1,1.5 -q";
  REQUIRE(run_ibvs(args + " --out " + q(d / "ref")).status == 0);  // 4 cells x 7 trials = 28 jobs
  std::string dirs;
  for (int k = 0; k < 4; ++k) {
    const auto dir = d / ("s" + std::to_string(k));
    REQUIRE(run_ibvs(args + " --threads 1 --shard " + std::to_string(k) + "/4 --out " + q(dir)).status == 0);
    const auto jobs = jobs_of(dir / "trials.csv", true);
    REQUIRE(jobs.size() == 7);
    for (std::size_t i = 0; i < jobs.size(); ++i) {
      const std::uint64_t p = 4 * i + static_cast<std::uint64_t>(k);  // position = 7 * cell + trial
      CHECK(jobs[i].first == p / 7);
      CHECK(jobs[i].second == p % 7);
    }
    dirs += " " + q(dir);
  }
  const RunResult r = run_ibvs("merge" + dirs + " --out " + q(d / "m"));
  INFO(r.out);
  REQUIRE(r.status == 0);
  require_same_results(d / "ref", d / "m", true);
}

TEST_CASE("shard: merge refuses mixed configs, missing, duplicated and unfinished shards", "[shard]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  auto shard = [&](const std::string& k, const std::string& name, const std::string& extra = "") {
    const RunResult r = run_ibvs("mc " + cfg + " --trials 6 --threads 1 -q --shard " + k + " --out " + q(d / name) + extra);
    INFO(r.out);
    REQUIRE(r.status == 0);
  };
  shard("0/3", "a0");
  shard("1/3", "a1");
  shard("2/3", "a2");
  shard("1/3", "b1", " --set control.gain=1.2");

  auto merge = [&](const std::string& dirs) { return run_ibvs("merge " + dirs + " --out " + q(d / "m")); };
  RunResult r = merge(q(d / "a0") + " " + q(d / "b1") + " " + q(d / "a2"));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("different configs") && Catch::Contains("b1"));

  r = merge(q(d / "a0") + " " + q(d / "a2"));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("missing shard 1/3"));

  std::filesystem::copy(d / "a1", d / "a1copy");
  r = merge(q(d / "a0") + " " + q(d / "a1") + " " + q(d / "a1copy") + " " + q(d / "a2"));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("shard 1/3 is given twice") && Catch::Contains("a1copy"));

  // A shard interrupted after one row (its manifest records that row and says incomplete): merge says how to finish it.
  const std::string text = read_file(d / "a2" / "trials.csv");
  const auto cut = text.find('\n', text.find('\n') + 1) + 1;
  d.write("a2/trials.csv", text.substr(0, cut));
  const RunResult sum = run_shell("sha256sum " + q(d / "a2" / "trials.csv"));
  REQUIRE(sum.status == 0);
  json m2 = json::parse(read_file(d / "a2" / "manifest.json"));
  m2["rows"] = {{"file", "trials.csv"}, {"count", 1}, {"sha256", sum.out.substr(0, 64)}, {"complete", false}};
  d.write("a2/manifest.json", sealed(m2).dump(2));
  r = merge(q(d / "a0") + " " + q(d / "a1") + " " + q(d / "a2"));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("holds 1 of its 2 trials") && Catch::Contains(" mc --resume "));
  CHECK_FALSE(std::filesystem::exists(d / "m" / "trials.csv"));

  // A folder that is no shard at all.
  std::filesystem::create_directories(d / "empty");
  r = merge(q(d / "a0") + " " + q(d / "empty"));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("manifest.json"));
}

TEST_CASE("shard: --shard must be K/N with K < N", "[shard]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  for (const char* bad : {"3/3", "1", "a/2", "0/0", "-1/2"}) {
    INFO(bad);
    const RunResult r = run_ibvs("mc " + cfg + " -q --shard " + std::string(bad) + " --out " + q(d / "o"));
    CHECK(r.status == 2);
    CHECK_THAT(r.out, Catch::Contains("shard"));
  }
}
