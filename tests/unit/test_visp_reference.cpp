// Every column of every row of our trace against the traces ViSP 3.5.0
// produced for the same configs (tests/data/visp/README.md), and ViSP's
// documented iteration counts for tutorial-ibvs-4pts.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "ibvs/scenario/config.hpp"
#include "ibvs/io/trace_writer.hpp"
#include "ibvs/sim/trial.hpp"
#include "support/cli.hpp"
#include "support/trace_rows.hpp"

using namespace ibvs;

namespace {

using Rows = test::TraceRows;

struct Compared {
  TrialResult r;
  int last_iteration = -1;
};

Compared compare_with_visp(const std::string& name) {
  const Config c = config::load(test::data_path("visp/" + name + ".json"));
  const auto ref = test::parse_csv(test::read_file(test::data_path("visp/" + name + ".trace.csv")));
  REQUIRE(ref.size() >= 2);

  Workspace ws(c);
  const TrialSetup setup = TrialSetup::nominal(c);
  Rows got;
  Compared out;
  out.r = run_trial(c, ws, setup, &got);

  // ViSP's traces hold the spec's columns; ours add columns after them.
  const std::vector<std::string> ours = io::trace_columns(ws.n, *ws.estimator);
  REQUIRE(ours.size() >= ref[0].size());
  const std::vector<std::string> header(ours.begin(), ours.begin() + static_cast<std::ptrdiff_t>(ref[0].size()));
  CHECK(header == ref[0]);
  REQUIRE(got.rows.size() == ref.size() - 1);

  std::vector<double> worst(header.size(), 0.0);
  for (std::size_t k = 0; k < got.rows.size(); ++k) {
    const auto& a = got.rows[k];
    const auto& b = ref[k + 1];
    REQUIRE(a.size() == ours.size());
    REQUIRE(b.size() == header.size());
    for (std::size_t j = 0; j < header.size(); ++j) {
      if (a[j].empty() || b[j].empty()) {
        INFO("row " << k << ", column " << header[j] << ": '" << a[j] << "' vs ViSP '" << b[j] << "'");
        CHECK(a[j] == b[j]);
        continue;
      }
      const double d = std::abs(std::stod(a[j]) - std::stod(b[j]));
      worst[j] = std::max(worst[j], std::isnan(d) ? INFINITY : d);
    }
  }
  for (std::size_t j = 0; j < header.size(); ++j) {
    INFO(name << ": column " << header[j] << ", max |ours - ViSP| = " << worst[j]);
    CHECK(worst[j] <= 1e-9);
  }
  out.last_iteration = std::stoi(got.rows.back().at(0));
  return out;
}

}  // namespace

TEST_CASE("ViSP tutorial-ibvs-4pts, constant gain 0.5: trace and 191 iterations", "[visp]") {
  const Compared c = compare_with_visp("visp-tutorial-constant");
  CHECK(c.r.status == Status::converged);
  CHECK(c.last_iteration == 191);  // ViSP's documentation
  CHECK(c.r.iterations == 191);
}

TEST_CASE("ViSP tutorial-ibvs-4pts, adaptive gain (4, 0.4, 30): trace and 91 iterations", "[visp]") {
  const Compared c = compare_with_visp("visp-tutorial-adaptive");
  CHECK(c.r.status == Status::converged);
  CHECK(c.last_iteration == 91);  // ViSP's documentation
  CHECK(c.r.iterations == 91);
}

TEST_CASE("ViSP six non-coplanar points with rpy and quaternion poses: trace", "[visp]") {
  const Compared c = compare_with_visp("six-points");
  CHECK(c.r.status == Status::converged);
}
