// The hot loop allocates nothing: every operator new in the test binary is
// counted, and so is every malloc (Eigen allocates through malloc); under
// AddressSanitizer its allocator hooks count both. A window around
// Trial::step() must see none, for every estimator in the registry and every
// interaction mode.
#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <string>
#include <vector>
#include <new>

#include "ibvs/scenario/config.hpp"
#include "ibvs/estimation/registry.hpp"
#include "ibvs/io/csv.hpp"
#include "ibvs/io/trace_writer.hpp"
#include "ibvs/sim/trial.hpp"
#include "support/cli.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

#if defined(__SANITIZE_ADDRESS__)  // GCC
#define IBVS_TEST_ASAN 1
#elif defined(__has_feature)  // Clang
#if __has_feature(address_sanitizer)
#define IBVS_TEST_ASAN 1
#endif
#endif

#if defined(IBVS_TEST_ASAN)
// AddressSanitizer owns malloc and operator new; replacing only some of their
// variants makes it report mismatched pairs (Catch2 uses nothrow new). Its
// allocator hooks see every allocation, new and malloc alike.
// Declared here: GCC ships the runtime but not <sanitizer/allocator_interface.h>.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void count_malloc(const volatile void*, std::size_t) { g_allocations.fetch_add(1, std::memory_order_relaxed); }
void ignore_free(const volatile void*) {}
[[maybe_unused]] const int g_hooks_installed = __sanitizer_install_malloc_and_free_hooks(count_malloc, ignore_free);
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t m) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, m);
}
void* realloc(void* p, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
}

// Every replaceable form that allocates with malloc is replaced together with
// its delete, so each pair stays malloc/free. GCC 12 cannot see that pairing
// once it inlines these and warns (-Wmismatched-new-delete) falsely.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
#endif

namespace {
class FormatSink final : public ibvs::TraceSink {
 public:
  void row(const ibvs::Trial& t) override { ibvs::io::format_trace_row(t, row_), row_.end(); }
  ibvs::io::CsvRow row_;
};
}  // namespace

TEST_CASE("the counter sees allocations (so the next test can fail)", "[alloc]") {
  const long before = g_allocations.load();
  auto* v = new std::vector<double>(100);
  delete v;
  CHECK(g_allocations.load() - before >= 2);
}

namespace {

/// The --set overrides each estimator needs besides its defaults: one entry per
/// estimator whose table has a required key. Keys that make the hot loop do more
/// (random modes, robust likelihoods) are set too. An estimator missing here
/// with a required key fails the test below: add it.
struct Minimal {
  std::string_view estimator;
  std::vector<std::string> sets;
};
const Minimal kMinimalKeys[] = {
    {"constant", {"estimator.depth=0.8"}},
    {"noisy", {"estimator.relative_error=0.1", "estimator.mode=random"}},
    {"gpf", {"estimator.particles=64", "estimator.likelihood=robust"}},
};

/// The overrides for est, or a message naming its required keys when it needs some and has none.
std::vector<std::string> sets_for(const ibvs::EstimatorInfo& est, std::string& missing) {
  for (const Minimal& m : kMinimalKeys)
    if (m.estimator == est.name) return m.sets;
  for (const auto& k : est.keys())
    if (k.default_json.empty()) missing += (missing.empty() ? "" : ", ") + k.name;
  return {};
}

}  // namespace

TEST_CASE("Trial::step allocates nothing once running, for every registered estimator and interaction", "[alloc]") {
  // Every estimator of the registry, so that one added later is covered without an edit here.
  REQUIRE(ibvs::all_estimators().size() >= 6);
  for (const ibvs::EstimatorInfo* est : ibvs::all_estimators()) {
    std::string missing;
    const std::vector<std::string> extra = sets_for(*est, missing);
    INFO("estimator " << est->name);
    if (!missing.empty())
      FAIL("estimator \"" << est->name << "\" has required keys (" << missing
                           << ") and no entry in kMinimalKeys of tests/unit/test_no_alloc.cpp");
    for (const char* mode : {"current", "desired", "mean"}) {
      INFO("interaction " << mode);
      std::vector<std::string> sets = {"estimator.type=\"" + std::string(est->name) + "\"",
                                       std::string("control.interaction=") + mode, "noise.pixel_sigma=0.5",
                                       "noise.velocity_sigma=[0.001, 0.05]", "noise.outlier_probability=0.01"};
      sets.insert(sets.end(), extra.begin(), extra.end());
      const ibvs::Config c = ibvs::config::load(ibvs::test::source_path("configs/visp-tutorial.json"), sets);
      REQUIRE(c.estimator_type == est->name);
      ibvs::Workspace ws(c);
      FormatSink sink;
      // Outliers may end a trial early (feature lost): go on with the next
      // trial's stream until enough running steps were watched.
      long allocated = 0;
      int steps = 0;
      for (std::uint64_t trial = 0; trial < 20 && steps < 50; ++trial) {
        const ibvs::TrialSetup setup = ibvs::TrialSetup::nominal(c, trial);
        ibvs::Trial t(c, ws, setup);
        for (int k = 0; k < 3; ++k) t.step(&sink);  // let the row buffer grow to its size
        // Only steps that go on count: the step that ends a trial may format its reason.
        for (; steps < 50; ++steps) {
          if (t.status() != ibvs::Status::running) break;
          const long before = g_allocations.load();
          if (t.step(&sink) != ibvs::Status::running) break;
          allocated += g_allocations.load() - before;
        }
      }
      CHECK(steps == 50);
      CHECK(allocated == 0);
    }
  }
}
