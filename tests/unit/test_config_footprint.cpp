// The up-front estimate of a run's memory and trace bytes (ibvs/sim/footprint.hpp):
// checked against what a real workspace allocates (glibc's own count) and what
// a real trace prints, and the refusal it drives.
#include <catch2/catch.hpp>

#include <malloc.h>

#include <string>

#include "ibvs/scenario/config.hpp"
#include "ibvs/config/diagnostics.hpp"
#include "ibvs/io/csv.hpp"
#include "ibvs/io/trace_writer.hpp"
#include "ibvs/sim/footprint.hpp"
#include "ibvs/sim/trial.hpp"

using namespace ibvs;
using nlohmann::json;

namespace {

json base() {
  return json::parse(R"({
    "camera": {"fx": 840, "fy": 840, "cx": 320, "cy": 240, "width": 640, "height": 480},
    "points": [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]],
    "initial_pose": {"translation": [0.15, -0.1, 1.0], "thetau_deg": [10, -10, 50]},
    "desired_pose": {"translation": [0, 0, 0.75], "thetau_deg": [0, 0, 0]},
    "control": {"gain": 0.5, "dt": 0.04, "max_iterations": 200, "tolerance": 1e-12},
    "noise": {"pixel_sigma": 0.3}
  })");
}

/// Bytes in use on glibc's heap (arena and mmap'd blocks).
std::size_t heap_in_use() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

/// Adds up the bytes of the rows a trace would hold.
class CountingSink final : public TraceSink {
 public:
  void row(const Trial& t) override {
    io::format_trace_row(t, row_);
    bytes += row_.end().size();
    ++rows;
  }
  std::uint64_t bytes = 0, rows = 0;

 private:
  io::CsvRow row_;
};

}  // namespace

TEST_CASE("footprint: a trace that runs to max_iterations stays within its bound", "[footprint]") {
  for (const char* est : {R"({"type": "true"})", R"({"type": "gpf", "particles": 50})", R"({"type": "ekf"})"}) {
    INFO(est);
    json j = base();
    j["estimator"] = json::parse(est);
    const Config c = config::parse(j, "c.json");
    const Footprint f = footprint(c);
    Workspace ws(c);
    CountingSink sink;
    const TrialResult r = run_trial(c, ws, TrialSetup::nominal(c), &sink);
    REQUIRE(r.status == Status::max_iterations);  // tolerance 1e-12: it cannot converge
    CHECK(sink.rows == f.trace_rows);              // the row bound is exact for such a trial
    std::uint64_t header = 0;
    for (const auto& name : io::trace_columns(ws.n, *ws.estimator)) header += name.size() + 1;
    CHECK(sink.bytes + header <= f.trace_bytes());
    CHECK(4 * (sink.bytes + header) >= f.trace_bytes());  // an upper bound, not a wild one
    UNSCOPED_INFO(est << ": trace " << sink.bytes + header << " bytes, bound " << f.trace_bytes());
  }
}

TEST_CASE("footprint: the workspace estimate covers what a workspace allocates", "[footprint]") {
  struct Case {
    const char* estimator;
    int grid;  // points: grid x grid
  };
  for (const Case& k : {Case{R"({"type": "gpf", "particles": 1000000})", 2}, Case{R"({"type": "true"})", 60},
                        Case{R"({"type": "ekf"})", 60}, Case{R"({"type": "gpf", "particles": 100})", 60}}) {
    INFO(k.estimator << ", " << k.grid << " x " << k.grid << " points");
    json j = base();
    j["estimator"] = json::parse(k.estimator);
    j["points"] = {{"generator", "grid"}, {"rows", k.grid}, {"cols", k.grid}, {"spacing", 0.2 / k.grid}};
    const Config c = config::parse(j, "c.json");
    const Footprint f = footprint(c);
    const std::size_t before = heap_in_use();
    std::size_t measured = 0;
    {
      Workspace ws(c);
      const TrialSetup setup = TrialSetup::nominal(c);
      (void)setup;
      measured = heap_in_use() - before;
    }
    if (measured == 0) {  // AddressSanitizer owns malloc: glibc's counters see nothing to compare with
      WARN("heap use not measurable here (sanitizer allocator); estimate " << f.workspace_bytes << " bytes");
      continue;
    }
    CHECK(f.workspace_bytes >= measured);
    CHECK(f.workspace_bytes <= 3 * measured + 65536);
  }
}

TEST_CASE("footprint: threads are capped by the trials, stats and traces add up over cells", "[footprint]") {
  json j = base();
  j["monte_carlo"] = {{"trials", 3}};
  const Config a = config::parse(j, "a.json");
  j["monte_carlo"] = {{"trials", 5}};
  j["control"]["max_iterations"] = 10;
  const Config b = config::parse(j, "b.json");
  const Config* cells[] = {&a, &b};
  const Estimate e = estimate(cells, {.threads = 64, .traces = true});
  CHECK(e.threads == 8);  // 3 + 5 trials
  CHECK(e.trials == 8);
  const Footprint fa = footprint(a), fb = footprint(b);
  CHECK(fa.workspace_bytes == fb.workspace_bytes);  // same points and estimator
  CHECK(e.memory_bytes == 8 * fa.workspace_bytes + 8 * 16);
  CHECK(e.trace_bytes == 3 * fa.trace_bytes() + 5 * fb.trace_bytes());
  CHECK(fb.trace_rows == 11);
  const Estimate run = estimate(cells, {.threads = 1, .traces = false, .keep_trial_stats = false});
  CHECK(run.trace_bytes == 0);
  CHECK(run.memory_bytes == fa.workspace_bytes);
}

TEST_CASE("footprint: over a limit is a ConfigError naming the need and the flag", "[footprint]") {
  const Config c = config::parse(base(), "c.json");
  const Config* cells[] = {&c};
  const Estimate e = estimate(cells, {.threads = 1, .traces = true, .keep_trial_stats = false});
  try {
    check_limits(e, {.memory_bytes = e.memory_bytes - 1, .trace_bytes = e.trace_bytes - 1}, "c.json", false);
    FAIL("no error");
  } catch (const config::ConfigError& x) {
    REQUIRE(x.items().size() == 2);
    CHECK_THAT(x.items()[0].message, Catch::StartsWith("this run needs about " + format_bytes(e.memory_bytes)) &&
                                         Catch::Contains("--allow-large"));
    CHECK_THAT(x.items()[1].message, Catch::StartsWith("the traces can reach " + format_bytes(e.trace_bytes)) &&
                                         Catch::Contains("201 rows") && Catch::Contains("--allow-large"));
  }
  CHECK_NOTHROW(check_limits(e, {.memory_bytes = e.memory_bytes, .trace_bytes = e.trace_bytes}, "c.json", false));
  CHECK_NOTHROW(check_limits(e, {.memory_bytes = 0, .trace_bytes = 0}, "c.json", true));
  CHECK(default_limits().memory_bytes > (std::uint64_t(1) << 28));  // any machine that runs the tests
  CHECK(format_bytes(512) == "512 B");
  CHECK(format_bytes(std::uint64_t(3) << 29) == "1.5 GiB");
}
