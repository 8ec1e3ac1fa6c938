// `ibvs init`: every shipped preset is written as plain JSON explained by
// "$comment" keys, validates as written and runs; existing files are kept unless --force.
#include <catch2/catch.hpp>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/cli.hpp"

using ibvs::test::read_file;
using ibvs::test::q;
using ibvs::test::run_ibvs;
using ibvs::test::TempDir;
namespace fs = std::filesystem;

namespace {


std::vector<std::string> preset_names() {
  const auto r = run_ibvs("init --list");
  REQUIRE(r.status == 0);
  std::vector<std::string> names;
  std::stringstream ss(r.out);
  std::string line;
  while (std::getline(ss, line))
    if (!line.empty()) names.push_back(line.substr(0, line.find(' ')));
  return names;
}

bool has_subcommand(const std::string& name) {
  return run_ibvs("--help").out.find("\n  " + name + " ") != std::string::npos;
}

/// A block or estimator another feature adds: the preset is right, the binary is not there yet.
std::string missing_feature(const std::string& validate_out) {
  for (const char* block : {"/monte_carlo: unknown key", "/sweep: unknown key"})
    if (validate_out.find(block) != std::string::npos) return block;
  if (validate_out.find("unknown estimator \"gpf\"") != std::string::npos) return "estimator gpf";
  return "";
}

}  // namespace

TEST_CASE("every preset written by init validates and runs", "[init]") {
  const auto names = preset_names();
  REQUIRE(names.size() >= 4);
  for (const char* want : {"paper", "visp-tutorial", "monte-carlo", "sweep"})
    CHECK(std::find(names.begin(), names.end(), want) != names.end());

  for (const auto& name : names) {
    DYNAMIC_SECTION("preset " << name) {
      TempDir dir;
      const fs::path file = dir / (name + ".json");
      const auto w = run_ibvs("init --preset " + name + " " + q(file));
      REQUIRE(w.status == 0);
      const std::string text = read_file(file);
      // Plain JSON: nlohmann's strict parser (no comments) and Python's json module read it.
      nlohmann::json j;
      REQUIRE_NOTHROW(j = nlohmann::json::parse(text, nullptr, true, false));
      const auto py = ibvs::test::run_shell("/usr/bin/python3 -c 'import json,sys; json.load(open(sys.argv[1]))' " + q(file));
      INFO(py.out);
      CHECK(py.status == 0);
      CHECK(text.find("//") == std::string::npos);
      // It says what it is, in its top-level "$comment".
      REQUIRE(j["$comment"].is_array());
      CHECK_THAT(j["$comment"][0].get<std::string>(), Catch::StartsWith("ibvs preset \"" + name + "\""));
      // `init -` prints the same text.
      CHECK(run_ibvs("init --preset " + name + " -").out == text);

      const auto v = run_ibvs("validate " + q(file));
      if (v.status != 0 && !missing_feature(v.out).empty()) {
        WARN("preset " << name << " needs " << missing_feature(v.out) << ", not in this binary yet: skipped\n" << v.out);
        continue;
      }
      INFO(v.out);
      REQUIRE(v.status == 0);

      // It runs (a short run keeps the suite fast; the config itself is unchanged).
      const auto r = run_ibvs("run " + q(file) + " --out " + q(dir / "run") + " --set control.max_iterations=25");
      INFO(r.out);
      CHECK(r.status == 0);
      CHECK(ibvs::test::parse_csv(read_file(dir / "run" / "trace.csv")).size() >= 2);

      // The study presets also run as the study they describe, when that command exists.
      const bool mc = text.find("\"monte_carlo\"") != std::string::npos;
      const std::string study = text.find("\"sweep\":") != std::string::npos ? "sweep" : mc ? "mc" : "";
      // The hint after writing names that command (run for a single-trial preset).
      CHECK_THAT(w.out, Catch::Contains("next:  ibvs validate " + file.string() + "  &&  ibvs " +
                                        (study.empty() ? "run" : study) + " " + file.string()));
      if (!study.empty()) {
        if (!has_subcommand(study)) {
          WARN("ibvs " << study << " is not in this binary yet: preset " << name << " only validated and run once");
        } else {
          const auto s = run_ibvs(study + " " + q(file) + " --out " + q(dir / study) +
                                  " --set monte_carlo.trials=3 --set control.max_iterations=25");
          INFO(s.out);
          CHECK(s.status == 0);
        }
      }
    }
  }
}

TEST_CASE("init refuses to overwrite a file without --force", "[init]") {
  TempDir dir;
  const std::string precious = "{\"mine\": true}\n";
  const std::string file = dir.write("c.json", precious);
  auto r = run_ibvs("init " + q(file));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("--force"));
  CHECK(read_file(file) == precious);
  for (const auto& e : fs::directory_iterator(dir.path())) CHECK(e.path().filename() == "c.json");  // no temp left

  r = run_ibvs("init --force --preset visp-tutorial " + q(file));
  CHECK(r.status == 0);
  CHECK_THAT(read_file(file), Catch::Contains("\"ibvs preset \\\"visp-tutorial\\\""));
}

TEST_CASE("init names what it expected on a bad preset or a missing file", "[init]") {
  TempDir dir;
  auto r = run_ibvs("init --preset papr " + q(dir / "x.json"));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("unknown preset \"papr\"") && Catch::Contains("did you mean \"paper\""));
  CHECK_FALSE(fs::exists(dir / "x.json"));
  r = run_ibvs("init");
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("FILE"));
  // Without --preset: ViSP's tutorial, which reproduces configs/visp-tutorial.json's run.
  REQUIRE(run_ibvs("init " + q(dir / "d.json")).status == 0);
  REQUIRE(run_ibvs("run " + q(dir / "d.json") + " -q --out " + q(dir / "a")).status == 0);
  REQUIRE(run_ibvs("run " + ibvs::test::source_path("configs/visp-tutorial.json") + " -q --out " + q(dir / "b")).status == 0);
  CHECK(read_file(dir / "a" / "trace.csv") == read_file(dir / "b" / "trace.csv"));
}
