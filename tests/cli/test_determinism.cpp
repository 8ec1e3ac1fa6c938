// Every estimator with state gives the same trials on any thread count: its
// buffers live in the thread's workspace and it draws only from the trial's
// generator. Driven through the real binary, as users run it.
#include <catch2/catch.hpp>

#include "support/cli.hpp"
#include "support/small_mc.hpp"

using namespace ibvs::test;

TEST_CASE("mc: every filter and observer gives byte-identical trials on 1 and 2 threads", "[mc][determinism]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kSmallMcConfig);
  for (const char* est : {R"({"type":"gpf","particles":64})", R"({"type":"ekf"})", R"({"type":"observer"})",
                          R"({"type":"lsq"})", R"({"type":"lsq","variant":"mvtb","prior_depth":0.9})"}) {
    INFO(est);
    const std::string set = " -q --trials 12 --set " + q(std::string("estimator=") + est);
    const auto r1 = run_ibvs("mc " + q(cfg) + set + " --threads 1 --out " + q(d / "t1"));
    const auto r2 = run_ibvs("mc " + q(cfg) + set + " --threads 2 --out " + q(d / "t2"));
    REQUIRE(r1.status == 0);
    REQUIRE(r2.status == 0);
    const std::string a = read_file(d / "t1/trials.csv"), b = read_file(d / "t2/trials.csv");
    REQUIRE(parse_csv(a).size() == 13);
    CHECK(a == b);
    std::filesystem::remove_all(d / "t1");
    std::filesystem::remove_all(d / "t2");
  }
}
