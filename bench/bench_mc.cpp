// Monte Carlo throughput: trials per second of the shipped study
// configs/mc/four-points-mc.json with each registered estimator (gpf at its
// default M = 200 particles), on 1 and 2 OpenMP threads (the speed-up is the
// ratio of the two items_per_second; targets in docs/performance.md: true
// >= 15,000 trials/s per core, 2 threads >= 1.9x). BM_StatsMemory: the heap a
// study's statistics hold after N trial rows (flat in N). Peak memory of a
// whole run is measured on the binary (docs/performance.md).
#include <benchmark/benchmark.h>

#include <malloc.h>

#include <cmath>
#include <map>
#include <string>

#include "ibvs/scenario/config.hpp"
#include "ibvs/config/diagnostics.hpp"
#include "ibvs/experiment/engines/runner.hpp"
#include "ibvs/experiment/records/stats.hpp"
#include "ibvs/random/rng.hpp"

namespace {

/// The estimator block used for each name; the others get {"type": NAME}.
nlohmann::json estimator_block(std::string_view name) {
  static const std::map<std::string, nlohmann::json, std::less<>> k = {
      {"constant", {{"type", "constant"}, {"depth", 0.75}}},
      {"noisy", {{"type", "noisy"}, {"relative_error", 0.1}, {"mode", "random"}}},
  };
  const auto it = k.find(name);
  return it != k.end() ? it->second : nlohmann::json{{"type", std::string(name)}};
}

void BM_MonteCarlo(benchmark::State& state, std::string estimator, int threads, std::uint64_t trials) {
  nlohmann::json j = ibvs::config::read_json(IBVS_SOURCE_DIR "/configs/mc/four-points-mc.json");
  j["estimator"] = estimator_block(estimator);
  ibvs::Config c;
  try {
    c = ibvs::config::parse(j, "four-points-mc.json");
  } catch (const ibvs::config::ConfigError& e) {
    state.SkipWithError(e.what());
    return;
  }
  const ibvs::Config* cells[] = {&c};
  ibvs::experiment::JobList jobs;
  jobs.add(0, 0, trials);
  ibvs::experiment::EngineOptions o;
  o.threads = threads;
  std::uint64_t converged = 0, rows = 0;
  for (auto _ : state) {
    ibvs::experiment::run_jobs(cells, jobs, o, [&](std::size_t, const ibvs::experiment::TrialRow& r) {
      converged += r.outcome == ibvs::experiment::Outcome::converged;
      ++rows;
    });
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * trials));
  state.counters["success"] = rows ? static_cast<double>(converged) / static_cast<double>(rows) : 0.0;
}

const int registered = [] {
  for (const ibvs::EstimatorInfo* e : ibvs::all_estimators()) {
    const std::string name(e->name);
    // Filters cost far more per trial: fewer trials per benchmark iteration.
    const std::uint64_t trials = (name == "gpf" || name == "ekf") ? 20 : 200;
    for (int threads : {1, 2})
      benchmark::RegisterBenchmark(("BM_MonteCarlo/" + name + "/threads:" + std::to_string(threads)).c_str(),
                                   BM_MonteCarlo, name, threads, trials)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();  // no MinTime here: --benchmark_min_time decides (ctest's run-once check)
  }
  return 0;
}();

// Heap held by one cell's statistics after `trials` rows like the true-depth
// study's (every row converged, with settle iterations and final errors).
void BM_StatsMemory(benchmark::State& state) {
  const auto trials = static_cast<std::uint64_t>(state.range(0));
  double bytes = 0;
  for (auto _ : state) {
    const std::size_t before = mallinfo2().uordblks;
    auto s = std::make_unique<ibvs::experiment::CellStats>();
    ibvs::Rng rng(1, 0);
    ibvs::experiment::TrialRow r;
    r.outcome = ibvs::experiment::Outcome::converged;
    for (std::uint64_t k = 0; k < trials; ++k) {
      r.iterations = 150 + static_cast<int>(150 * rng.uniform());
      r.rows = r.iterations + 1;
      r.depth_error_pct_mean = 1e-3 * std::exp(rng.normal());
      r.final_true_error_norm_px = 0.3 * std::exp(0.5 * rng.normal());
      r.depth_settle_5pct = r.depth_settle_1pct = 0;
      s->add(r);
    }
    bytes = static_cast<double>(mallinfo2().uordblks - before);
    benchmark::DoNotOptimize(s.get());
  }
  state.counters["heap_bytes"] = bytes;
  state.counters["bytes_per_trial"] = bytes / static_cast<double>(trials);
}
BENCHMARK(BM_StatsMemory)->Arg(10000)->Arg(1000000)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
