// One estimator update (predict + measurement update of every point), as the
// loop calls it: gpf with M particles and 4 points (the target on the
// dispatched path: <= 5 ns per particle per point at M = 1000, <= 7 at M = 200;
// IBVS_ISA=generic|avx2 caps the path), beside the ekf and the observer.
// Counters: ns_per_particle_point, and allocs_per_iter (operator new calls
// inside estimate(), which must be 0).
// The counting operator new/delete pair below is malloc/free on purpose; GCC
// cannot see that and warns at every inlined delete.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include <nlohmann/json.hpp>

#include "ibvs/scenario/config.hpp"

namespace {
std::atomic<long> g_allocs{0};
}  // namespace

void* operator new(std::size_t n) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

using namespace ibvs;
using json = nlohmann::json;

std::unique_ptr<DepthEstimator> make(const json& est) {
  json j = json::parse(R"({
    "camera": {"fx": 1000, "fy": 1000, "cx": 320, "cy": 240, "width": 640, "height": 480},
    "points": [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]],
    "initial_pose": {"translation": [0.2, 0.1, 1.6], "thetau_deg": [10, -15, 25]},
    "desired_pose": {"translation": [0, 0, 1.0], "thetau_deg": [0, 0, 0]},
    "noise": {"pixel_sigma": 0.5}})");
  j["estimator"] = est;
  const Config c = config::parse(j, "bench.json");
  return c.make_estimator(EstimatorSetup{c.camera, 4, 0.5, 0.04});
}

void run(benchmark::State& state, const json& est, long particles) {
  auto e = make(est);
  const int n = 4;
  VecX s(2 * n), z(n), zs(n), zhat(n), zstd(n);
  for (int i = 0; i < n; ++i) s.segment<2>(2 * i) = Vec2(0.1 * (i % 2 ? 1 : -1), 0.1 * (i < 2 ? -1 : 1));
  z.setConstant(1.5);
  zs.setConstant(1.0);
  const Twist v = (Twist() << 0.05, -0.02, 0.03, 0.01, 0.02, -0.01).finished();
  // The cost does not depend on the motion's values; an identity motion keeps
  // the belief stationary however many iterations the benchmark runs.
  const SE3 T = SE3::identity();
  const Twist v0 = Twist::Zero();
  const SE3 I = SE3::identity();
  Rng rng(1, 0);
  e->reset();
  e->estimate(Frame{0, s, z, zs, I, v0}, rng, zhat, zstd);
  const Frame f{1, s, z, zs, T, v};
  long allocs = 0;
  for (auto _ : state) {
    const long a0 = g_allocs.load(std::memory_order_relaxed);
    e->estimate(f, rng, zhat, zstd);
    allocs += g_allocs.load(std::memory_order_relaxed) - a0;
    benchmark::DoNotOptimize(zhat.data());
  }
  state.counters["allocs_per_iter"] = benchmark::Counter(double(allocs) / double(state.iterations()));
  if (particles > 0)
    state.counters["ns_per_particle_point"] =
        benchmark::Counter(double(particles) * n * 1e-9, benchmark::Counter::kIsIterationInvariantRate |
                                                             benchmark::Counter::kInvert);
}

void BM_gpf(benchmark::State& state) {
  const long M = state.range(0);
  run(state, {{"type", "gpf"}, {"particles", M}, {"parametrization", "inverse_depth"}}, M);
}
// The paper's variant (iid draws and the process-noise floor they need, as the shipped
// configs set them): the default's moment matching costs the difference.
void BM_gpf_iid(benchmark::State& state) {
  const long M = state.range(0);
  run(state,
      {{"type", "gpf"}, {"particles", M}, {"parametrization", "inverse_depth"}, {"sampling", "iid"},
       {"min_process_noise", {0.0005, 0.025}}},
      M);
}
void BM_gpf_cartesian(benchmark::State& state) {
  const long M = state.range(0);
  run(state, {{"type", "gpf"}, {"particles", M}, {"parametrization", "cartesian"}}, M);
}
void BM_gpf_robust(benchmark::State& state) {
  const long M = state.range(0);
  run(state, {{"type", "gpf"}, {"particles", M}, {"likelihood", "robust"}}, M);
}
void BM_ekf(benchmark::State& state) { run(state, {{"type", "ekf"}}, 0); }
void BM_ekf_cartesian(benchmark::State& state) { run(state, {{"type", "ekf"}, {"parametrization", "cartesian"}}, 0); }
void BM_observer(benchmark::State& state) { run(state, {{"type", "observer"}}, 0); }
void BM_observer_spherical(benchmark::State& state) { run(state, {{"type", "observer"}, {"projection", "spherical"}}, 0); }

}  // namespace

BENCHMARK(BM_gpf)->Arg(200)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_gpf_iid)->Arg(200)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_gpf_cartesian)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_gpf_robust)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ekf)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ekf_cartesian)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_observer)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_observer_spherical)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
