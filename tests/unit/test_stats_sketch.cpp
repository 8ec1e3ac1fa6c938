// The statistics in flat memory: integer histograms give the quantiles of the
// sorted values bit for bit; the real-valued sketch is exact up to its limit
// and within its stated relative bound past it, whatever the order of the
// values. Expected values come from sorting every value (quantile(std::vector)).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "ibvs/experiment/records/stats.hpp"
#include "ibvs/random/rng.hpp"

using namespace ibvs;
using namespace ibvs::experiment;

namespace {

constexpr double kPs[] = {0.0, 0.001, 0.01, 0.1, 0.25, 0.5, 0.75, 0.9, 0.99, 0.999, 1.0};

/// Shuffles v with the Fisher-Yates algorithm on rng (deterministic).
void shuffle(std::vector<double>& v, Rng& rng) {
  for (std::size_t i = v.size(); i > 1; --i) {
    const auto j = static_cast<std::size_t>(rng.uniform() * static_cast<double>(i));
    std::swap(v[i - 1], v[std::min(j, i - 1)]);
  }
}

}  // namespace

TEST_CASE("IntHistogram quantiles equal those of the sorted values, bit for bit", "[stats]") {
  Rng rng(61, 0);
  for (int n : {1, 2, 3, 10, 101, 5000}) {
    IntHistogram h;
    std::vector<double> v;
    for (int i = 0; i < n; ++i) {
      const int x = static_cast<int>(rng.uniform() * rng.uniform() * 2000);  // skewed, with repeats
      h.add(x);
      v.push_back(x);
    }
    INFO("n " << n);
    CHECK(h.size() == static_cast<std::uint64_t>(n));
    for (double p : kPs) CHECK(quantile(h, p) == quantile(v, p));
  }
  // Values on both sides of the dense limit (a run with a large max_iterations).
  IntHistogram big;
  std::vector<double> w;
  for (int i = 0; i < 3000; ++i) {
    const int x = i % 3 == 0 ? static_cast<int>(rng.uniform() * 100) : static_cast<int>(rng.uniform() * 1e8);
    big.add(x);
    w.push_back(x);
  }
  for (double p : kPs) CHECK(quantile(big, p) == quantile(w, p));
  IntHistogram empty;
  CHECK(empty.empty());
  CHECK(std::isnan(quantile(empty, 0.5)));
}

TEST_CASE("QuantileSketch is exact up to its limit", "[stats]") {
  Rng rng(62, 0);
  QuantileSketch s;
  std::vector<double> v;
  for (std::size_t i = 0; i < QuantileSketch::kExactLimit; ++i) {
    const double x = std::exp(3 * rng.normal());
    s.add(x);
    v.push_back(x);
  }
  REQUIRE(s.exact());
  CHECK(s.buckets() == 0);
  for (double p : kPs) CHECK(quantile(s, p) == quantile(v, p));
  CHECK(std::isnan(quantile(QuantileSketch{}, 0.5)));
}

TEST_CASE("QuantileSketch past its limit: within 2^-11 of the exact quantile, in any order", "[stats]") {
  REQUIRE(QuantileSketch::kRelativeError == std::ldexp(1.0, -11));
  Rng rng(63, 0);
  // Log-normal over ~20 decades, exact zeros and a few repeated values: what
  // depth errors, NEES and pixel errors look like, and harder.
  const std::size_t n = 3 * QuantileSketch::kExactLimit + 12345;
  std::vector<double> v;
  v.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double u = rng.uniform();
    if (u < 0.02)
      v.push_back(0.0);
    else if (u < 0.05)
      v.push_back(0.75);
    else
      v.push_back(std::exp(4 * rng.normal()));
  }
  QuantileSketch a, b;
  for (double x : v) a.add(x);
  std::vector<double> w = v;
  shuffle(w, rng);
  for (double x : w) b.add(x);
  REQUIRE_FALSE(a.exact());
  CHECK(a.size() == n);
  std::vector<double> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  for (double p : kPs) {
    const double exact = quantile(v, p);
    const double got = quantile(a, p);
    INFO("p " << p << ": exact " << exact << ", sketch " << got);
    CHECK(std::abs(got - exact) <= QuantileSketch::kRelativeError * exact);
    CHECK(quantile(b, p) == got);  // the order of the values does not matter
  }
  // Every order statistic, not only the quantiles asked for.
  double worst = 0;
  for (std::size_t k = 0; k < n; k += 97) {
    const double e = sorted[k];
    const double d = std::abs(a.nth(k) - e);
    if (e > 0) worst = std::max(worst, d / e);
    else CHECK(d == 0);
  }
  INFO("worst relative error of an order statistic " << worst);
  CHECK(worst <= QuantileSketch::kRelativeError);
  CHECK(worst > 0);  // the sketch is really in use
  // Memory: buckets of 2^-10 relative width over the ~2^7 binades the values span.
  CHECK(a.buckets() < 128 * 1024);
}

TEST_CASE("QuantileSketch: negative values, infinities and NaN", "[stats]") {
  Rng rng(64, 0);
  QuantileSketch s;
  std::vector<double> v;
  const std::size_t n = QuantileSketch::kExactLimit + 1000;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = (i % 3 == 0 ? -1.0 : 1.0) * std::exp(2 * rng.normal());
    s.add(x);
    v.push_back(x);
  }
  s.add(std::numeric_limits<double>::infinity());
  s.add(-std::numeric_limits<double>::infinity());
  s.add(std::nan(""));
  REQUIRE_FALSE(s.exact());
  std::sort(v.begin(), v.end());
  CHECK(s.nth(0) == -std::numeric_limits<double>::infinity());
  CHECK(s.nth(n + 1) == std::numeric_limits<double>::infinity());
  CHECK(std::isnan(s.nth(n + 2)));  // NaN last
  for (std::size_t k = 0; k < n; k += 101) {
    INFO("k " << k << ": exact " << v[k] << ", sketch " << s.nth(k + 1));
    CHECK(std::abs(s.nth(k + 1) - v[k]) <= QuantileSketch::kRelativeError * std::abs(v[k]));
  }
}

TEST_CASE("CellStats keeps counts and quantiles of the rows it is given", "[stats]") {
  Rng rng(65, 0);
  CellStats cs;
  std::vector<double> it, de, te, s5;
  for (int i = 0; i < 3000; ++i) {
    TrialRow r;
    r.outcome = i % 5 == 0 ? Outcome::max_iterations : Outcome::converged;
    r.iterations = 100 + static_cast<int>(rng.uniform() * 300);
    r.rows = r.iterations + 1;
    r.depth_error_pct_mean = std::exp(rng.normal());
    r.final_true_error_norm_px = std::exp(rng.normal());
    if (i % 2 == 0) r.depth_settle_5pct = static_cast<int>(rng.uniform() * 50);
    cs.add(r);
    if (r.outcome == Outcome::converged) it.push_back(r.iterations);
    de.push_back(r.depth_error_pct_mean);
    te.push_back(r.final_true_error_norm_px);
    if (r.depth_settle_5pct) s5.push_back(*r.depth_settle_5pct);
  }
  CHECK(cs.done() == 3000);
  CHECK(cs.count(Outcome::max_iterations) == 600);
  CHECK(cs.iterations().size() == it.size());
  CHECK(cs.settle(0).size() == s5.size());
  CHECK(cs.settle(1).empty());
  CHECK(cs.nees().empty());  // NaN nees_mean: no zstd
  for (double p : {0.5, 0.9}) {
    CHECK(quantile(cs.iterations(), p) == quantile(it, p));
    CHECK(quantile(cs.depth_errors(), p) == quantile(de, p));
    CHECK(quantile(cs.true_errors(), p) == quantile(te, p));
    CHECK(quantile(cs.settle(0), p) == quantile(s5, p));
  }
}
