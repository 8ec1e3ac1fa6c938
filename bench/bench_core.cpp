// Core loop speed: one IBVS iteration (4 points, true depth) and whole runs.
#include <benchmark/benchmark.h>

#include "ibvs/scenario/config.hpp"
#include "ibvs/io/csv.hpp"
#include "ibvs/io/trace_writer.hpp"
#include "ibvs/sim/trial.hpp"

namespace {

const ibvs::Config& tutorial() {
  static const ibvs::Config c = [] {
    ibvs::Config cfg = ibvs::config::load(IBVS_SOURCE_DIR "/configs/visp-tutorial.json");
    return cfg;
  }();
  return c;
}

// One iteration: measure, estimate, L_hat, pinv, v, move. A trial is restarted
// when it ends, outside the timed region.
void BM_Iteration4PointsTrueDepth(benchmark::State& state) {
  ibvs::Config c = tutorial();
  c.tolerance = 1e-300;  // never converge: every step is a full iteration
  c.max_iterations = 1 << 30;
  ibvs::Workspace ws(c);
  const ibvs::TrialSetup setup = ibvs::TrialSetup::nominal(c);
  auto trial = std::make_unique<ibvs::Trial>(c, ws, setup);
  int steps = 0;
  for (auto _ : state) {
    if (trial->step() != ibvs::Status::running || ++steps == 400) {
      state.PauseTiming();
      trial = std::make_unique<ibvs::Trial>(c, ws, setup);
      steps = 0;
      state.ResumeTiming();
    }
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Iteration4PointsTrueDepth);

// A whole tutorial run (192 iterations), nothing written.
void BM_TutorialRun(benchmark::State& state) {
  const ibvs::Config& c = tutorial();
  ibvs::Workspace ws(c);
  const ibvs::TrialSetup setup = ibvs::TrialSetup::nominal(c);
  for (auto _ : state) {
    auto r = ibvs::run_trial(c, ws, setup);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_TutorialRun)->Unit(benchmark::kMicrosecond);

// The same run formatting every trace row (as `ibvs run` does, minus the disk).
class FormatSink final : public ibvs::TraceSink {
 public:
  void row(const ibvs::Trial& t) override {
    ibvs::io::format_trace_row(t, row_);
    bytes += row_.end().size();
  }
  std::size_t bytes = 0;

 private:
  ibvs::io::CsvRow row_;
};

void BM_TutorialRunWithTrace(benchmark::State& state) {
  const ibvs::Config& c = tutorial();
  ibvs::Workspace ws(c);
  const ibvs::TrialSetup setup = ibvs::TrialSetup::nominal(c);
  FormatSink sink;
  for (auto _ : state) {
    auto r = ibvs::run_trial(c, ws, setup, &sink);
    benchmark::DoNotOptimize(r);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(sink.bytes));
}
BENCHMARK(BM_TutorialRunWithTrace)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
