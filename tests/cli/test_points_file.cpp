// /points as {"file": "pts.csv"} (docs/config-reference.md), through the real
// binary: the same run as the points written inline, the forms a file may
// take, errors that name the file and the line, and a study that resumes and
// merges without the file (its points are in the resolved config).
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cluster_support.hpp"

using namespace ibvs::test;
using namespace ibvs::test::cluster;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

/// kSmallMcConfig with its /points replaced.
std::string with_points(const json& points) {
  json c = json::parse(kSmallMcConfig);
  c["points"] = points;
  return c.dump(2);
}

}  // namespace

TEST_CASE("points file: CSV, blanks, comments and a header give the run of the inline points", "[config][points]") {
  TempDir d;
  const std::string inline_cfg = d.write("inline.json", kSmallMcConfig);
  REQUIRE(run_ibvs("run " + q(inline_cfg) + " -q --out " + q(d / "inline")).status == 0);
  const std::string want = read_file(d / "inline" / "trace.csv");
  // The same four points (kSmallMcConfig's), written four ways.
  const std::vector<std::string> files = {
      "-0.1,-0.1,0\n0.1,-0.1,0\n0.1,0.1,0\n-0.1,0.1,0\n",
      "X,Y,Z\n-0.1,-0.1,0\n0.1,-0.1,0\n0.1,0.1,0\n-0.1,0.1,0",  // a header, no final newline
      "# measured 2026-12-01\n-0.1 -0.1 0\n\n0.1\t-0.1\t0  # a comment\n0.1; 0.1; 0\r\n-1e-1 1.0e-1 -0\n",
      "x y z\n-0.1 -0.1 0.0\n0.1 -0.1 0.0\n0.1 0.1 0.0\n-0.1 0.1 0.0\n",
  };
  fs::create_directories(d / "cfg" / "data");
  for (std::size_t i = 0; i < files.size(); ++i) {
    INFO(files[i]);
    d.write("cfg/data/p.txt", files[i]);
    const std::string cfg = d.write("cfg/c.json", with_points({{"file", "data/p.txt"}}));
    // Run from another folder: the file is found relative to the config's folder.
    const RunResult r = run_shell("cd / && " + q(std::string(IBVS_BINARY)) + " run " + q(cfg) + " -q --out " +
                                  q(d / ("f" + std::to_string(i))) + " </dev/null");
    INFO(r.out);
    REQUIRE(r.status == 0);
    CHECK(read_file(d / ("f" + std::to_string(i)) / "trace.csv") == want);
    const json run = json::parse(read_file(d / ("f" + std::to_string(i)) / "run.json"));
    CHECK(run["resolved_config"]["points"] == json::parse(kSmallMcConfig)["points"]);
  }
}

TEST_CASE("points file: errors name the file and the line, and exit 2", "[config][points][hostile]") {
  TempDir d;
  const auto refused = [&](const std::string& text, const std::string& message) {
    INFO(text);
    d.write("p.csv", text);
    const std::string cfg = d.write("c.json", with_points({{"file", "p.csv"}}));
    const RunResult r = run_ibvs("validate " + q(cfg));
    INFO(r.out);
    CHECK(r.status == 2);
    CHECK_THAT(r.out, Catch::Contains(cfg + ": /points/file: ") && Catch::Contains(message));
  };
  refused("-0.1,-0.1,0\n0.1,-0.1\n0.1,0.1,0\n-0.1,0.1,0\n", "p.csv: line 2: expected three finite numbers");
  refused("-0.1,-0.1,0\n0.1,-0.1,0\n0.1,0.1,nan\n-0.1,0.1,0\n", "p.csv: line 3:");
  refused("X,Y,Z\n1,2,3\nY,Z,X\n", "p.csv: line 3:");  // a header only as the first line
  refused("X,Y,Z\n0,0,1\n", "expected at least 3 points, found 1");
  refused("", "expected at least 3 points, found 0");
  // Not a file of points at all.
  std::string cfg = d.write("c.json", with_points({{"file", "missing.csv"}}));
  RunResult r = run_ibvs("validate " + q(cfg));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("/points/file: ") && Catch::Contains("missing.csv: cannot open: no such file"));
  cfg = d.write("c.json", with_points({{"file", "/dev/zero"}}));
  r = run_ibvs("validate " + q(cfg));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("/dev/zero: is a character device, not a regular file; expected a file of points"));
  cfg = d.write("c.json", with_points({{"file", 3}, {"extra", true}}));
  r = run_ibvs("validate " + q(cfg));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("/points/extra: unknown key") && Catch::Contains("/points/file: expected the name"));
}

TEST_CASE("points file: a study resumes and merges without the file", "[config][points][resume]") {
  TempDir d;
  d.write("p.csv", "-0.1,-0.1,0\n0.1,-0.1,0\n0.1,0.1,0\n-0.1,0.1,0\n");
  const std::string cfg = d.write("c.json", with_points({{"file", "p.csv"}}));
  const std::string inline_cfg = d.write("inline.json", kSmallMcConfig);
  REQUIRE(run_ibvs("mc " + q(inline_cfg) + " -q --trials 8 --out " + q(d / "ref")).status == 0);
  for (const char* k : {"0", "1"})
    REQUIRE(run_ibvs("mc " + q(cfg) + " -q --trials 8 --shard " + std::string(k) + "/2 --out " + q(d / ("s" + std::string(k))))
                .status == 0);
  fs::remove(d / "p.csv");
  const RunResult r = run_ibvs("merge " + q(d / "s0") + " " + q(d / "s1") + " --out " + q(d / "m"));
  INFO(r.out);
  REQUIRE(r.status == 0);
  // The points inline and from a file are the same config: the same rows.
  CHECK(read_file(d / "m" / "trials.csv") == read_file(d / "ref" / "trials.csv"));
}

TEST_CASE("lines file: the lines of a file give the run of the inline lines, and errors name the file and the line",
          "[config][points][lines]") {
  TempDir d;
  json c = json::parse(read_file(source_path("configs/features/lines-ekf.json")));
  c.erase("$schema");
  const json lines = c["features"]["lines"];
  const std::string inline_cfg = d.write("inline.json", c.dump(2));
  REQUIRE(run_ibvs("run " + q(inline_cfg) + " -q --out " + q(d / "inline")).status == 0);
  // The same lines, one per row: X1 Y1 Z1 X2 Y2 Z2, with a header and a comment.
  std::string text = "x1,y1,z1,x2,y2,z2\n# the square's four sides\n";
  for (const json& l : lines)
    text += fmt::format("{},{},{},{},{},{}\n", l[0][0].get<double>(), l[0][1].get<double>(), l[0][2].get<double>(),
                        l[1][0].get<double>(), l[1][1].get<double>(), l[1][2].get<double>());
  fs::create_directories(d / "cfg");
  d.write("cfg/lines.csv", text);
  c["features"]["lines"] = {{"file", "lines.csv"}};
  const std::string file_cfg = d.write("cfg/file.json", c.dump(2));
  REQUIRE(run_ibvs("run " + q(file_cfg) + " -q --out " + q(d / "file")).status == 0);
  CHECK(read_file(d / "file" / "trace.csv") == read_file(d / "inline" / "trace.csv"));

  d.write("cfg/lines.csv", "0,0,0,0.1,0,0\n0,0,0,0.1,0\n");
  const RunResult r = run_ibvs("validate " + q(file_cfg));
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::Contains("/features/lines/file: ") && Catch::Contains("lines.csv: line 2: expected six finite numbers"));
  d.write("cfg/lines.csv", "0,0,0,0,0,0\n");
  const RunResult same = run_ibvs("validate " + q(file_cfg));
  CHECK(same.status == 2);
  CHECK_THAT(same.out, Catch::Contains("expected two different points"));
}
