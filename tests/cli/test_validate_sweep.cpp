// ibvs validate checks every cell of a sweep, as ibvs sweep would parse it.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "support/small_mc.hpp"

using namespace ibvs::test;
using nlohmann::json;

TEST_CASE("validate: every sweep cell is parsed and the first failing ones are named", "[validate]") {
  TempDir d;
  json cfg = json::parse(kSmallMcConfig);
  // Cells 0-3, 6-15 have a negative gain (invalid); cells 4, 5 (gain 0.5) are valid.
  cfg["sweep"] = {{"vary", {{{"key", "control.gain"}, {"values", {-1, -2, 0.5, -3, -4, -5, -6, -7}}},
                            {{"key", "noise.pixel_sigma"}, {"values", {0, 1}}}}}};
  const std::string bad = d.write("bad.json", cfg.dump(2));
  const RunResult r = run_ibvs("validate " + q(bad));
  INFO(r.out);
  CHECK(r.status == 2);
  CHECK(r.out.find("/control/gain: sweep cell 0 (control.gain=-1, noise.pixel_sigma=0): must be > 0") != std::string::npos);
  CHECK(r.out.find("sweep cell 6 (control.gain=-3, noise.pixel_sigma=0)") != std::string::npos);  // the fifth failing cell
  CHECK(r.out.find("sweep cell 4 ") == std::string::npos);  // valid
  CHECK(r.out.find("sweep cell 7 ") == std::string::npos);  // failing, but past the first five: counted
  CHECK(r.out.find("/sweep: and 9 more of the 16 sweep cells are not valid configs") != std::string::npos);
  // ibvs sweep refuses the same config (and runs nothing).
  CHECK(run_ibvs("sweep " + q(bad) + " -q --out " + q(d / "s")).status == 2);

  // The valid grid passes and says how many cells it checked.
  cfg["sweep"]["vary"][0]["values"] = {0.5, 1};
  const std::string good = d.write("good.json", cfg.dump(2));
  const RunResult ok = run_ibvs("validate " + q(good));
  CHECK(ok.status == 0);
  CHECK(ok.out.find("4 sweep cells") != std::string::npos);
  // A sweep key that exists in no block fails in every cell, with its key path.
  cfg["sweep"]["vary"][1]["key"] = "noise.pixel_sigmaa";
  const RunResult typo = run_ibvs("validate " + q(d.write("typo.json", cfg.dump(2))));
  CHECK(typo.status == 2);
  CHECK(typo.out.find("/noise/pixel_sigmaa") != std::string::npos);
}
