// run.json beside trace.csv (docs/file-formats.md), the version from git, and
// the provenance fields mc and sweep add to summary.json.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <regex>

#include <csignal>

#include "support/cli.hpp"
#include "support/process.hpp"
#include "support/small_mc.hpp"

using namespace ibvs::test;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

/// The last row of a trace, by column name.
std::map<std::string, std::string> last_row(const fs::path& trace) {
  const auto t = parse_csv(read_file(trace));
  std::map<std::string, std::string> m;
  for (std::size_t i = 0; i < t[0].size(); ++i) m[t[0][i]] = t.back()[i];
  return m;
}

}  // namespace

TEST_CASE("version: --version names the project version and the commit", "[run_record]") {
  const RunResult r = run_ibvs("--version");
  REQUIRE(r.status == 0);
  std::smatch m;
  // 0.1.0+g<hash>[-dirty] when built from a git checkout, 0.1.0 alone without git.
  REQUIRE(std::regex_match(r.out, m, std::regex(R"(\d+\.\d+\.\d+(\+g([0-9a-f]{7,})(-dirty)?)?\n)")));
  const RunResult head = run_shell("git -C " + q(source_path("")) + " rev-parse HEAD");
  if (head.status != 0) {
    CHECK(!m[1].matched);  // no repository: the project version alone
    return;
  }
  // The commit the build was configured at (a commit reconfigures): the source tree's HEAD.
  REQUIRE(m[1].matched);
  CHECK(head.out.rfind(m[2].str(), 0) == 0);
}

TEST_CASE("run: run.json records the result, the config and where the run came from", "[run_record]") {
  TempDir d;
  const std::string cfg = source_path("configs/visp-tutorial.json");
  const RunResult r = run_ibvs("run " + q(cfg) + " -q --set control.max_iterations=40 --set 'name=a b' --out " + q(d / "r"));
  REQUIRE(r.status == 0);
  const json j = json::parse(read_file(d / "r/run.json"));
  const auto last = last_row(d / "r/trace.csv");
  CHECK(j["kind"] == "run");
  CHECK(j["status"] == "max_iterations");
  CHECK(j["iterations"] == std::stoi(last.at("iteration")));
  CHECK(j["rows"] == parse_csv(read_file(d / "r/trace.csv")).size() - 1);
  CHECK(j["final_error_norm"].get<double>() == Approx(std::stod(last.at("error_norm"))).epsilon(1e-12));
  CHECK(j["final_error_norm_px"].get<double>() == Approx(std::stod(last.at("error_norm_px"))).epsilon(1e-12));
  // Per point: the final z and zhat of the trace's last row, and the error computed from them.
  const auto& p = j["points"];
  REQUIRE(p["z"].size() == 4);
  double worst = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    const double z = std::stod(last.at("z_" + std::to_string(i))), zhat = std::stod(last.at("zhat_" + std::to_string(i)));
    CHECK(p["z"][i].get<double>() == Approx(z).epsilon(1e-12));
    CHECK(p["zhat"][i].get<double>() == Approx(zhat).epsilon(1e-12));
    CHECK(p["depth_error_pct"][i].get<double>() == Approx(100 * std::abs(zhat - z) / z).epsilon(1e-9));
    worst = std::max(worst, 100 * std::abs(zhat - z) / z);
  }
  CHECK(j["depth_error_pct_max"].get<double>() == Approx(worst).epsilon(1e-9));
  CHECK(j["resolved_config"]["control"]["max_iterations"] == 40);
  CHECK(j["resolved_config"]["name"] == "a b");
  CHECK(j["seed"] == j["resolved_config"]["seed"]);
  CHECK(j["trial"].is_null());
  CHECK(j["estimator"] == j["resolved_config"]["estimator"]["type"]);
  CHECK(j["ibvs_version"] == run_ibvs("--version").out.substr(0, run_ibvs("--version").out.size() - 1));
  // The command line as typed, each word shell-quoted where it needs it.
  const std::string cl = j["command_line"];
  CHECK(cl.find(" run ") != std::string::npos);
  CHECK(cl.find("--set 'name=a b'") != std::string::npos);
  CHECK(cl.find("--set control.max_iterations=40") != std::string::npos);
  CHECK(std::regex_match(j["start_time"].get<std::string>(), std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ)")));
  CHECK(j["wall_time_s"].get<double>() >= 0);
  CHECK(j["files"]["trace"] == "trace.csv");
  CHECK(j["files"]["record"] == "run.json");
}

TEST_CASE("run: --trial K is recorded in run.json", "[run_record]") {
  TempDir d;
  const std::string cfg = d.write("mc.json", kSmallMcConfig);
  REQUIRE(run_ibvs("run " + q(cfg) + " -q --trial 5 --out " + q(d / "r")).status == 0);
  CHECK(json::parse(read_file(d / "r/run.json"))["trial"] == 5);
}

TEST_CASE("run: run.json is a result file of the folder: refused without --force, replaced with it", "[run_record]") {
  TempDir d;
  const std::string cfg = source_path("configs/visp-tutorial.json");
  fs::create_directories(d / "r");
  std::ofstream(d / "r/run.json") << "{}";  // only run.json: still an earlier result
  const RunResult refused = run_ibvs("run " + q(cfg) + " -q --out " + q(d / "r"));
  CHECK(refused.status == 2);
  CHECK(refused.out.find("run.json") != std::string::npos);
  CHECK(read_file(d / "r/run.json") == "{}");
  REQUIRE(run_ibvs("run " + q(cfg) + " -q --force --out " + q(d / "r")).status == 0);
  CHECK(json::parse(read_file(d / "r/run.json"))["status"] == "converged");
  // A second run without --force is refused, and leaves no temporary behind.
  CHECK(run_ibvs("run " + q(cfg) + " -q --out " + q(d / "r")).status == 2);
  for (const auto& e : fs::directory_iterator(d / "r")) CHECK(e.path().filename().string().find(".tmp.") == std::string::npos);
}

TEST_CASE("mc and sweep: summary.json records the version and the command line", "[run_record]") {
  TempDir d;
  const std::string cfg = d.write("mc.json", kSmallMcConfig);
  REQUIRE(run_ibvs("mc " + q(cfg) + " -q --trials 3 --out " + q(d / "m")).status == 0);
  const json m = json::parse(read_file(d / "m/summary.json"));
  const std::string version = run_ibvs("--version").out;
  CHECK(m["ibvs_version"] == version.substr(0, version.size() - 1));
  CHECK(m["command_line"].get<std::string>().find(" mc " + cfg + " -q --trials 3 --out ") != std::string::npos);
  REQUIRE(run_ibvs("sweep " + q(cfg) + " -q --trials 2 --vary control.gain=1,1.5 --out " + q(d / "s")).status == 0);
  const json s = json::parse(read_file(d / "s/summary.json"));
  CHECK(s["ibvs_version"] == m["ibvs_version"]);
  CHECK(s["command_line"].get<std::string>().find(" sweep ") != std::string::npos);
  CHECK(s["command_line"].get<std::string>().find("--vary control.gain=1,1.5") != std::string::npos);
}

TEST_CASE("run: an interrupted run writes run.json with status interrupted", "[run_record][signal]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  const auto dir = d / "r";
  // One long trial (its error never reaches the tolerance under pixel noise).
  const pid_t pid = spawn_ibvs({"run", cfg, "-q", "--set", "control.max_iterations=1000000", "--set",
                                "control.tolerance=1e-9", "--out", dir.string()},
                               d / "log");
  REQUIRE(wait_for([&] {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.path().filename().string().rfind("trace.csv.tmp.", 0) == 0 && e.file_size(ec) > 0) return true;
    return false;
  }));
  ::kill(pid, SIGINT);
  CHECK(wait_exit(pid, std::chrono::seconds(60)) == 1);
  const json j = json::parse(read_file(dir / "run.json"));
  CHECK(j["status"] == "interrupted");
  CHECK(j["rows"] == parse_csv(read_file(dir / "trace.csv")).size() - 1);
  CHECK(j["iterations"].get<int>() < 1000000);
}
