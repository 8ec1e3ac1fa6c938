// Hostile input through the real binary: each is
// refused with exit status 2, a message that names the file and what was
// expected and found, no crash, no library exception text, and nothing written.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <string>

#include "support/cli.hpp"
#include "support/refusal.hpp"
#include "support/small_mc.hpp"

using namespace ibvs::test;
namespace fs = std::filesystem;

TEST_CASE("hostile: a config nested 100000 levels is refused, not a SIGSEGV", "[cli][hostile]") {
  TempDir d;
  std::string text = kGood;
  text.insert(text.size() - 1, ", \"sweep\": " + std::string(100000, '[') + std::string(100000, ']'));
  const std::string cfg = d.write("deep.json", text);
  for (const char* cmd : {"validate", "run", "mc"}) {
    const RunResult r = run_ibvs(std::string(cmd) + " " + q(cfg) + (cmd[0] == 'v' ? "" : " --out " + q(d / "o")));
    refused(r, d / "o");
    CHECK_THAT(r.out, Catch::StartsWith(cfg + ": /sweep/0/0") && Catch::Contains("line 8, column") &&
                          Catch::Contains("nested deeper than 64 levels"));
  }
  // The same through --set.
  const std::string good = d.write("good.json", kGood);
  const RunResult s = run_ibvs("validate " + q(good) + " --set 'name=" + std::string(100000, '[') + "'");
  refused(s, d / "o");
  CHECK_THAT(s.out, Catch::Contains("--set name=[[[[") && Catch::Contains("deeper than 64 levels"));
}

TEST_CASE("hostile: an endless device, a directory and a large file as CONFIG", "[cli][hostile]") {
  TempDir d;
  // A character device is not a regular file: refused from stat, before any byte is read.
  RunResult r = run_ibvs("validate /dev/urandom");
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::StartsWith("/dev/urandom: is a character device, not a regular file; expected a JSON file"));
  r = run_ibvs("validate " + q(d.path()));
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::Contains("is a directory; expected a JSON file") && !Catch::Contains("malformed"));
  const std::string big = d.write("big.json", std::string(17 << 20, ' ') + kGood);
  r = run_ibvs("validate " + q(big));
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::Contains(std::to_string((17 << 20) + std::string(kGood).size()) + " bytes"));
}

TEST_CASE("hostile: duplicate keys name the key path and both lines", "[cli][hostile]") {
  TempDir d;
  std::string text = kGood;
  text.replace(text.find("\"tolerance\""), 0, "\n    \"gain\": 0.9, ");  // control.gain again, on line 7
  const std::string cfg = d.write("dup.json", text);
  const RunResult r = run_ibvs("run " + q(cfg) + " --out " + q(d / "o"));
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::StartsWith(cfg + ": /control/gain: duplicate key \"gain\" at line 7 (first at line 6)"));
}

TEST_CASE("hostile: a number beyond a double names file, key, line and column", "[cli][hostile]") {
  TempDir d;
  std::string text = kGood;
  text.replace(text.find("0.5, \"dt\""), 3, "1e999");
  const std::string cfg = d.write("big.json", text);
  const RunResult r = run_ibvs("run " + q(cfg) + " --out " + q(d / "o"));
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::StartsWith(cfg + ": /control/gain: " + where(text, "1e999") + ": number out of range: 1e999"));
  const RunResult s = run_ibvs("validate " + q(d.write("g.json", kGood)) + " --set control.gain=1e999");
  refused(s, d / "o");
  CHECK_THAT(s.out, Catch::Contains("--set control.gain=1e999: number out of range"));
}

TEST_CASE("hostile: values of 1e308 are reported as an overflow, not Z = nan", "[cli][hostile]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kGood);
  RunResult r = run_ibvs("run " + q(cfg) + " --out " + q(d / "o") + " --set initial_pose.translation=[1e308,0,1]");
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::Contains("/initial_pose: point 0 at this pose overflows double arithmetic") &&
                        Catch::Contains("from translation [1e+308, 0, 1]"));
  // A Monte Carlo draw: a rotation sigma of 1e308 deg makes R NaN (today: "behind the camera (Z = -nan m)").
  r = run_ibvs("run " + q(cfg) + " --out " + q(d / "o") + " --trial 0 --set monte_carlo.initial_rotation_sigma_deg=1e308");
  INFO(r.out);
  CHECK(r.status == 1);  // the config is valid; no trial can start
  CHECK_THAT(r.out, Catch::Contains("point 0 at the drawn pose overflows double arithmetic") &&
                        Catch::Contains("/monte_carlo sigmas too large"));
  CHECK_THAT(r.out, Catch::Contains("rotation 1.745e+306, 0 rad") && !Catch::Contains("behind the camera"));
  CHECK_FALSE(fs::exists(d / "o" / "trace.csv"));
}

TEST_CASE("hostile: --trials, --threads and --trial say what was expected and found", "[cli][hostile]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  RunResult r = run_ibvs("mc " + q(cfg) + " --trials abc --out " + q(d / "o"));
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::Contains("--trials: expected a whole number from 1 to 1000000000, found \"abc\""));
  r = run_ibvs("mc " + q(cfg) + " --trials 0 --out " + q(d / "o"));
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::Contains("--trials: expected a whole number from 1 to 1000000000, found 0"));
  r = run_ibvs("sweep " + q(cfg) + " --threads 2.5 --vary seed=1,2 --out " + q(d / "o"));
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::Contains("--threads: expected a whole number from 1 to 4096, found \"2.5\""));
  r = run_ibvs("run " + q(cfg) + " --trial -3 --out " + q(d / "o"));
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::Contains("--trial: expected a whole number from 0 to"));
}

TEST_CASE("hostile: a trace of many GB is refused up front unless --allow-large", "[cli][hostile]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kGood);
  // dt 1e-9 and 1e8 iterations: up to 1e8 rows of 44 fields.
  const std::string sets = " --set control.dt=1e-9 --set control.max_iterations=100000000";
  RunResult r = run_ibvs("run " + q(cfg) + sets + " --out " + q(d / "o"));
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::StartsWith(cfg + ": the traces can reach ") && Catch::Contains("GiB") &&
                        Catch::Contains("100000001 rows") && Catch::Contains("--allow-large"));
  // mc --traces: the sum over the trials (24 x 80 iterations is small; 10^8 trials are not).
  const std::string mc = d.write("mc.json", kSmallMcConfig);
  CHECK(run_ibvs("mc " + q(mc) + " -q --traces --out " + q(d / "m1")).status == 0);
  r = run_ibvs("mc " + q(mc) + " -q --traces --trials 100000000 --out " + q(d / "m2"));
  refused(r, d / "m2");
  CHECK_THAT(r.out, Catch::Contains("100000000 traces of up to 81 rows"));
  // Asked for: the same run goes ahead (it converges long before 10^8 iterations).
  r = run_ibvs("run " + q(cfg) + " -q --allow-large --set control.max_iterations=100000000 --out " + q(d / "o"));
  INFO(r.out);
  CHECK(r.status == 0);
  CHECK(fs::exists(d / "o" / "trace.csv"));
}

TEST_CASE("hostile: a run that cannot fit in memory is refused with how much it needs", "[cli][hostile]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  // gpf keeps 8 doubles per particle per thread: 10^7 particles x 4096 threads is about
  // 2.4 TiB, beyond the physical memory of any machine these tests run on.
  const RunResult r = run_ibvs("mc " + q(cfg) + " --set " + q("estimator={\"type\": \"gpf\", \"particles\": 10000000}") +
                               " --trials 4096 --threads 4096 --out " + q(d / "o"));
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::Contains("this run needs about 2.") && Catch::Contains("TiB of memory (4096 threads x 610 MiB") &&
                        Catch::Contains("--allow-large"));
}
