// Core loop speed: one IBVS iteration (4 points, true depth; target <= 250 ns,
// docs/performance.md), its parts (pseudo-inverse, interaction matrix, SE(3)
// exponential), the iteration with the Monte Carlo config's pixel noise, and
// whole runs.
#include <benchmark/benchmark.h>

#include "ibvs/scenario/config.hpp"
#include "ibvs/features/interaction.hpp"
#include "ibvs/geometry/se3.hpp"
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
void iterate(benchmark::State& state, ibvs::Config c) {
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

void BM_Iteration4PointsTrueDepth(benchmark::State& state) { iterate(state, tutorial()); }
BENCHMARK(BM_Iteration4PointsTrueDepth);

// The same with configs/mc/four-points-mc.json's pixel noise (0.5 px: 8 normals per iteration).
void BM_Iteration4PointsPixelNoise(benchmark::State& state) {
  ibvs::Config c = tutorial();
  c.noise.pixel_sigma = 0.5;
  iterate(state, c);
}
BENCHMARK(BM_Iteration4PointsPixelNoise);

/// L, e of the tutorial's first iteration.
struct FirstIteration {
  ibvs::MatX6 L;
  ibvs::VecX e, s, z;  // L = stack_interaction(s, z)
  FirstIteration() {
    const ibvs::Config& c = tutorial();
    ibvs::Workspace ws(c);
    const ibvs::TrialSetup setup = ibvs::TrialSetup::nominal(c);
    ibvs::Trial t(c, ws, setup);
    t.step();
    L = t.interaction_used(), e = ws.e, s = ws.s, z = ws.zhat;
  }
};

// x = pinv(L) e, 8 x 6: the fast path (3x3 blocks), and the general one it falls back to.
void BM_PinvSolve(benchmark::State& state) {
  const FirstIteration f;
  ibvs::PinvSolver solver(f.L.rows());
  ibvs::Vec6 x;
  for (auto _ : state) {
    benchmark::DoNotOptimize(solver.solve(f.L, f.e, x));
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BM_PinvSolve);

// The same x from the points' closed forms (what the loop calls for control.interaction "current").
void BM_PinvSolvePoints(benchmark::State& state) {
  const FirstIteration f;
  ibvs::PinvSolver solver(f.L.rows());
  ibvs::Vec6 x;
  for (auto _ : state) {
    benchmark::DoNotOptimize(solver.solve_points(f.s, f.z, f.e, x));
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BM_PinvSolvePoints);

void BM_PinvSolveGeneral(benchmark::State& state) {
  const FirstIteration f;
  ibvs::PinvSolver solver(f.L.rows());
  ibvs::Vec6 x;
  for (auto _ : state) {
    benchmark::DoNotOptimize(solver.solve_general(f.L, f.e, x));
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BM_PinvSolveGeneral);

void BM_StackInteraction(benchmark::State& state) {
  const ibvs::Config& c = tutorial();
  ibvs::Workspace ws(c);
  for (Eigen::Index i = 0; i < ws.n; ++i) ws.X_c.col(i) = c.cMo.act(c.points.col(i));
  ibvs::project(ws.X_c, ws.s, ws.z);
  for (auto _ : state) {
    ibvs::stack_interaction(ws.s, ws.z, ws.L);
    benchmark::DoNotOptimize(ws.L.data());
  }
}
BENCHMARK(BM_StackInteraction);

void BM_SE3Exp(benchmark::State& state) {
  ibvs::Twist xi;
  xi << 0.01, -0.02, 0.005, 0.03, -0.01, 0.02;
  for (auto _ : state) {
    benchmark::DoNotOptimize(xi.data());
    const ibvs::SE3 T = ibvs::SE3::exp(xi);
    benchmark::DoNotOptimize(&T);
  }
}
BENCHMARK(BM_SE3Exp);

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
