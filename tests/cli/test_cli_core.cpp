// The binary as a user drives it: exit codes, files written or not, messages.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "support/cli.hpp"

using ibvs::test::q;
using ibvs::test::run_ibvs;
using ibvs::test::TempDir;
namespace fs = std::filesystem;

namespace {
const std::string kTutorial = ibvs::test::source_path("configs/visp-tutorial.json");
}  // namespace

TEST_CASE("run writes a trace and a summary, exit 0", "[cli]") {
  TempDir dir;
  const auto r = run_ibvs("run " + kTutorial + " --out " + q(dir / "out"));
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("converged") && Catch::Contains("191 iterations"));
  const auto rows = ibvs::test::parse_csv(ibvs::test::read_file(dir / "out" / "trace.csv"));
  REQUIRE(rows.size() == 193);  // header + iterations 0..191
  CHECK(rows[0][0] == "iteration");
  // the spec's columns, then true_error_norm_px, the active-estimation pair and
  // (after the estimator's columns: none for "true") cond_L
  CHECK(rows[0].size() == 16 + 5 * 4 + 4);
  CHECK(rows[0][16 + 5 * 4] == "true_error_norm_px");
  CHECK(rows[0][16 + 5 * 4 + 1] == "excitation");
  CHECK(rows[0][16 + 5 * 4 + 2] == "null_velocity_norm");
  CHECK(rows[1][16 + 5 * 4 + 2] == "0");  // the classic law has no null space
  CHECK(rows[0].back() == "cond_L");
  CHECK(std::stod(rows[1].back()) > 1);
  CHECK(rows.back()[0] == "191");
  // No temporary file is left behind: the trace and its record only.
  for (const auto& e : fs::directory_iterator(dir / "out"))
    CHECK((e.path().filename() == "trace.csv" || e.path().filename() == "run.json"));
}

TEST_CASE("an existing trace is kept unless --force", "[cli]") {
  TempDir dir;
  fs::create_directories(dir / "out");
  const std::string marker = "precious\n";
  std::ofstream(dir / "out" / "trace.csv") << marker;
  auto r = run_ibvs("run " + kTutorial + " --out " + q(dir / "out"));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("--force"));
  CHECK(ibvs::test::read_file(dir / "out" / "trace.csv") == marker);
  r = run_ibvs("run " + kTutorial + " --out " + q(dir / "out") + " --force");
  CHECK(r.status == 0);
  CHECK(ibvs::test::read_file(dir / "out" / "trace.csv") != marker);
}

TEST_CASE("bad configs exit 2, name file and key path, write nothing", "[cli]") {
  TempDir dir;
  struct Case {
    std::string set, path, fragment;
  };
  const std::vector<Case> cases = {
      {"camera.fx=-840", "/camera/fx", "must be > 0"},
      {"control.dt=0", "/control/dt", "must be > 0"},
      {"points=[[0,0,0],[0.1,0,0]]", "/points", "at least 3 points"},
      {"control.tolrance=1", "/control/tolrance", "did you mean \"tolerance\""},
      {"camera.fx=abc", "/camera/fx", "expected a number"},
      {"initial_pose.translation=[0,0,-1]", "/initial_pose", "behind the camera"},
      {"initial_pose.rpy_deg=[0,0,0]", "/initial_pose", "exactly one of"},
      {"estimator.type=gfp", "/estimator/type", "unknown estimator"},
      {"camera.fx=1e999", "/camera/fx", "number out of range"},
  };
  for (const auto& c : cases) {
    INFO(c.set);
    const auto r = run_ibvs("run " + kTutorial + " --out " + q(dir / "out") + " --set '" + c.set + "'");
    CHECK(r.status == 2);
    CHECK_THAT(r.out, Catch::Contains(kTutorial + ": " + c.path + ": ") && Catch::Contains(c.fragment));
    CHECK_FALSE(fs::exists(dir / "out"));
  }
}

TEST_CASE("malformed JSON and missing files exit 2", "[cli]") {
  TempDir dir;
  const std::string bad = dir.write("bad.json", "{\"camera\": [1, 2,, 3]}");
  auto r = run_ibvs("validate " + q(bad));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("line 1, column") && Catch::Contains("malformed JSON"));
  r = run_ibvs("validate " + q(dir / "nope.json"));
  CHECK(r.status == 2);
  r = run_ibvs("run " + q(dir / "nope.json"));
  CHECK(r.status == 2);
}

TEST_CASE("validate reports every problem at once", "[cli]") {
  const auto r = run_ibvs("validate " + kTutorial + " --set camera.fx=0 --set control.gain=-1 --set noise.pixel_sigma=x");
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("/camera/fx") && Catch::Contains("/control/gain") &&
                        Catch::Contains("/noise/pixel_sigma"));
  const auto ok = run_ibvs("validate " + kTutorial);
  CHECK(ok.status == 0);
  CHECK_THAT(ok.out, Catch::Contains("ok"));
}

TEST_CASE("command-line mistakes exit 2, help exits 0", "[cli]") {
  CHECK(run_ibvs("").status == 2);
  CHECK(run_ibvs("frobnicate").status == 2);
  CHECK(run_ibvs("run").status == 2);
  CHECK(run_ibvs("run " + kTutorial + " --no-such-flag").status == 2);
  CHECK(run_ibvs("run " + kTutorial + " --set novalue").status == 2);
  const auto h = run_ibvs("--help");
  CHECK(h.status == 0);
  CHECK_THAT(h.out, Catch::Contains("run") && Catch::Contains("validate"));
  CHECK(run_ibvs("run --help").status == 0);
}

TEST_CASE("run: overrides given with --set change the trace", "[cli]") {
  TempDir dir;
  const auto r = run_ibvs("run " + kTutorial + " -q --out " + q(dir / "a") +
                          " --set estimator.type=constant --set estimator.depth=0.75");
  REQUIRE(r.status == 0);
  const auto rows = ibvs::test::parse_csv(ibvs::test::read_file(dir / "a" / "trace.csv"));
  REQUIRE(rows.size() > 2);
  CHECK(rows[1][19] == "0.75");  // zhat_0
  CHECK(rows[1][20].empty());    // zstd_0: the estimator has none
}

TEST_CASE("command-line mistakes say what was wrong, exit 2", "[cli]") {
  struct Case {
    std::string args;
    std::vector<std::string> says;
  };
  // CLI11 alone said "A subcommand is required", "dir is required" and
  // "--format: At Most 1 required but received 2" for these.
  const std::vector<Case> cases = {
      {"frobnicate", {"ibvs: unknown subcommand 'frobnicate'; expected one of: run, validate, ", "ibvs --help"}},
      {"rn " + kTutorial, {"unknown subcommand 'rn' (did you mean 'run'?)"}},
      {"--versio", {"ibvs: unknown option '--versio' (did you mean '--version'?)", "ibvs --help"}},
      {"show -x", {"ibvs show: unknown option '-x'\n", "ibvs show --help"}},
      {"run " + kTutorial + " --fource", {"ibvs run: unknown option '--fource' (did you mean '--force'?)"}},
      {"show a b", {"ibvs show: unexpected argument 'b'"}},
      {"plot . --format png --format pdf", {"ibvs plot: --format takes one value, found 2 ('png', 'pdf')"}},
      {"keys --tsv --schema", {"ibvs keys: --tsv and --schema cannot be given together"}},
      {"validate", {"ibvs validate: CONFIG is missing"}},
      {"", {"ibvs: expected a subcommand, one of: run, validate, "}},
  };
  for (const auto& c : cases) {
    const auto r = run_ibvs(c.args);
    INFO("ibvs " << c.args << "\n" << r.out);
    CHECK(r.status == 2);
    for (const auto& s : c.says) CHECK_THAT(r.out, Catch::Contains(s));
    CHECK_THAT(r.out, !Catch::Contains("A subcommand is required") && !Catch::Contains("At Most") &&
                          !Catch::Contains(" is required"));
  }
  // The unknown option comes first: it is why DIR seems to be missing.
  CHECK_THAT(run_ibvs("show -x").out, Catch::StartsWith("ibvs show: unknown option '-x'"));
}

TEST_CASE("show of a study: NEES in words, and a stopped run counts the trials that finished", "[cli]") {
  TempDir dir;
  const std::string mc = ibvs::test::source_path("configs/mc/four-points-mc.json");
  REQUIRE(run_ibvs("mc " + q(mc) + " --trials 3 -q --set estimator.type=ekf --out " + q(dir / "mc")).status == 0);
  auto r = run_ibvs("show " + q(dir / "mc"));
  INFO(r.out);
  CHECK(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("NEES") && Catch::Contains("estimated depth sigma") && !Catch::Contains("zstd"));

  // The same rows as a run stopped before any trial had its verdict: every status
  // (and reason) "interrupted", summary.json partial. No manifest.json: it would
  // vouch for the rows as the run wrote them, and refuse these.
  auto rows = ibvs::test::parse_csv(ibvs::test::read_file(dir / "mc" / "trials.csv"));
  REQUIRE(rows.size() == 4);
  std::string text;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (k > 0) rows[k][2] = rows[k].back() = "interrupted";
    for (std::size_t j = 0; j < rows[k].size(); ++j) text += (j ? "," : "") + rows[k][j];
    text += "\n";
  }
  fs::create_directories(dir / "stopped");
  std::ofstream(dir / "stopped" / "trials.csv", std::ios::binary) << text;
  std::string summary = ibvs::test::read_file(dir / "mc" / "summary.json");
  const auto at = summary.find("\"partial\": false");
  REQUIRE(at != std::string::npos);
  summary.replace(at, 16, "\"partial\": true");
  std::ofstream(dir / "stopped" / "summary.json", std::ios::binary) << summary;
  r = run_ibvs("show " + q(dir / "stopped"));
  INFO(r.out);
  CHECK_THAT(r.out, Catch::Contains("interrupted: 0 of 3 trials finished") && Catch::Contains("interrupted 3") &&
                        !Catch::Contains("3 of 3 trials"));
}
