// Monte Carlo throughput: trials per second of the shipped study
// configs/mc/four-points-mc.json with each registered estimator, on 1 and 2
// OpenMP threads (the speed-up is the ratio of the two items_per_second).
// Peak memory of 100,000 trials is measured on the binary (README, Monte Carlo).
#include <benchmark/benchmark.h>

#include <map>
#include <string>

#include "ibvs/scenario/config.hpp"
#include "ibvs/config/diagnostics.hpp"
#include "ibvs/experiment/engines/runner.hpp"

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
          ->UseRealTime()
          ->MinTime(1.0);
  }
  return 0;
}();

}  // namespace

BENCHMARK_MAIN();
