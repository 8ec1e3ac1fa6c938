// `ibvs show DIR` prints the summary a run printed, byte for byte (--no-color),
// for each kind of result folder; and refuses what is not one.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "support/small_mc.hpp"

using namespace ibvs::test;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

/// stdout of a command (stderr apart: progress and warnings go there).
RunResult stdout_of(const std::string& args) {
  return run_shell(q(std::string(IBVS_BINARY)) + " " + args + " </dev/null 2>/dev/null");
}

}  // namespace

TEST_CASE("show: a run folder prints the summary ibvs run printed", "[show]") {
  TempDir d;
  const std::string cfg = source_path("configs/visp-tutorial.json");
  const std::string dir = (d / "r").string();
  for (const std::string& set : std::vector<std::string>{"", "--set estimator.type=constant --set estimator.depth=0.6 --set control.max_iterations=30"}) {
    INFO(set);
    const RunResult run = stdout_of("run " + q(cfg) + " --no-color --force " + set + " --out " + q(dir));
    REQUIRE(run.status == 0);
    REQUIRE(run.out.find("final error") != std::string::npos);
    const RunResult show = stdout_of("show --no-color " + q(dir));
    CHECK(show.status == 0);
    CHECK(show.out == run.out);
  }
  // --json prints run.json itself.
  const RunResult j = stdout_of("show --json " + q(dir));
  REQUIRE(j.status == 0);
  CHECK(json::parse(j.out) == json::parse(read_file(d / "r/run.json")));
}

TEST_CASE("show: mc, sweep and shard folders print what their run printed", "[show]") {
  TempDir d;
  const std::string cfg = d.write("mc.json", kSmallMcConfig);
  const std::string m = (d / "m").string(), s = (d / "s").string(), sh = (d / "sh").string();
  const RunResult mc = stdout_of("mc " + q(cfg) + " --threads 2 --out " + q(m));
  REQUIRE(mc.status == 0);
  CHECK(stdout_of("show " + q(m)).out == mc.out);
  const RunResult sw = stdout_of("sweep " + q(cfg) + " --trials 4 --vary control.gain=1,1.5 --vary noise.pixel_sigma=0,1 --out " + q(s));
  REQUIRE(sw.status == 0);
  CHECK(stdout_of("show " + q(s)).out == sw.out);
  CHECK(json::parse(stdout_of("show --json " + q(s)).out) == json::parse(read_file(d / "s/summary.json")));
  // A shard's line, but for its wall time, which no file records.
  const RunResult shard = stdout_of("mc " + q(cfg) + " --shard 1/3 --out " + q(sh));
  REQUIRE(shard.status == 0);
  const std::string shown = stdout_of("show " + q(sh)).out;
  const std::size_t conv = shard.out.find(" converged, "), arrow = shard.out.find(" -> ");
  REQUIRE(conv != std::string::npos);
  REQUIRE(arrow != std::string::npos);
  CHECK(shown == shard.out.substr(0, conv + 10) + shard.out.substr(arrow));
  CHECK(shown.rfind("small-mc: shard 1/3: 8 of 8 trials (24 in the whole run), ", 0) == 0);
}

TEST_CASE("show: a batch folder lists its members, then prints each summary", "[show]") {
  TempDir d;
  fs::create_directories(d / "a");
  const std::string mc = d.write("a/mc.json", kSmallMcConfig);
  const std::string run = source_path("configs/visp-tutorial.json");
  const std::string out = (d / "b").string();
  REQUIRE(run_ibvs("batch " + q(mc) + " " + q(run) + " -q --out " + q(out)).status == 0);
  const RunResult show = stdout_of("show --no-color " + q(out));
  REQUIRE(show.status == 0);
  const std::string want_mc = stdout_of("show --no-color " + q(out + "/mc")).out;
  const std::string want_run = stdout_of("show --no-color " + q(out + "/visp-tutorial")).out;
  CHECK(show.out.find("batch of 2 results") != std::string::npos);
  CHECK(show.out.find("  mc             mc                done\n") != std::string::npos);
  CHECK(show.out.find("  visp-tutorial  run               converged\n") != std::string::npos);
  CHECK(show.out.find("== " + out + "/mc\n" + want_mc) != std::string::npos);
  CHECK(show.out.find("== " + out + "/visp-tutorial\n" + want_run) != std::string::npos);
  CHECK(want_run.find("converged after") != std::string::npos);
}

TEST_CASE("show: an older run folder with only trace.csv says so and prints its last row", "[show]") {
  TempDir d;
  const std::string dir = (d / "r").string();
  REQUIRE(run_ibvs("run " + q(source_path("configs/visp-tutorial.json")) + " -q --out " + q(dir)).status == 0);
  fs::remove(d / "r/run.json");
  const auto rows = parse_csv(read_file(d / "r/trace.csv"));
  const RunResult show = stdout_of("show --no-color " + q(dir));
  CHECK(show.status == 0);
  CHECK(show.out.find("no run.json") != std::string::npos);
  CHECK(show.out.find("iterations   " + rows.back()[0] + " ") != std::string::npos);
  CHECK(show.out.find("final error  " + rows.back()[2] + " (normalized), " + rows.back()[3] + " px") != std::string::npos);
  CHECK(show.out.find("(" + std::to_string(rows.size() - 1) + " rows)") != std::string::npos);
}

TEST_CASE("show: an empty or unknown folder exits 2 saying what was expected", "[show]") {
  TempDir d;
  fs::create_directories(d / "empty");
  d.write("empty/notes.txt", "mine");
  for (const std::string& dir : {(d / "empty").string(), (d / "missing").string()}) {
    const RunResult r = run_ibvs("show " + q(dir));
    CHECK(r.status == 2);
    CHECK(r.out.find("is not a result folder: expected run.json") != std::string::npos);
  }
  // A record that is not what ibvs writes: exit 2 naming it.
  fs::create_directories(d / "bad");
  d.write("bad/run.json", "{\"kind\": \"run\"}");
  const RunResult bad = run_ibvs("show " + q(d / "bad"));
  CHECK(bad.status == 2);
  CHECK(bad.out.find("run.json") != std::string::npos);
}

TEST_CASE("show: a cloud of 100000 points keeps the run summary to a few lines", "[show]") {
  TempDir d;
  const std::string cfg = d.write("cloud.json", R"({
    "name": "cloud",
    "camera": {"fx": 840, "fy": 840, "cx": 320, "cy": 240, "width": 640, "height": 480},
    "points": {"generator": "cloud", "count": 100000, "size": [0.2, 0.2, 0.05]},
    "initial_pose": {"translation": [0.01, 0, 1.0], "thetau_deg": [0, 0, 5]},
    "desired_pose": {"translation": [0, 0, 1.0], "thetau_deg": [0, 0, 0]},
    "control": {"gain": 0.5, "dt": 0.04, "max_iterations": 2},
    "estimator": {"type": "constant", "depth": 0.9}
  })");
  const std::string dir = (d / "r").string();
  const RunResult run = stdout_of("run " + q(cfg) + " --no-color --allow-large --out " + q(dir));
  INFO(run.out);
  REQUIRE(run.status == 0);
  const auto lines = std::count(run.out.begin(), run.out.end(), '\n');
  CHECK(lines <= 12);
  CHECK(run.out.find("(100000 points in all)") != std::string::npos);
  CHECK(run.out.find("  worst") != std::string::npos);
  // The worst points shown are the largest errors of run.json.
  const json j = json::parse(read_file(d / "r/run.json"));
  const auto& e = j["points"]["depth_error_pct"];
  REQUIRE(e.size() == 100000);
  std::size_t argmax = 0;
  for (std::size_t i = 1; i < e.size(); ++i)
    if (e[i].get<double>() > e[argmax].get<double>()) argmax = i;
  const std::string worst_line = run.out.substr(run.out.find("  worst"));
  CHECK(worst_line.find(" " + std::to_string(argmax) + ": ") != std::string::npos);
  CHECK(stdout_of("show --no-color " + q(dir)).out == run.out);
}
