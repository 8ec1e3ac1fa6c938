#include "ibvs/experiment/records/summary.hpp"

#include <cmath>

#include <fmt/format.h>

namespace ibvs::experiment {

namespace {
using experiment::Outcome;

nlohmann::json number(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

/// When the mean depth error settled below 5 % (j = 0) or 1 % (j = 1): how
/// many of the trials with rows did, and the median and p90 of their iteration.
nlohmann::json settle_json(const experiment::CellStats& s, int j) {
  const auto& v = s.settle(j);
  return {{"settled", v.size()},
          {"of", s.depth_errors().size()},
          {"median", number(experiment::quantile(v, 0.5))},
          {"p90", number(experiment::quantile(v, 0.9))}};
}

constexpr Outcome kAll[] = {Outcome::converged, Outcome::max_iterations, Outcome::feature_lost,
                            Outcome::diverged,  Outcome::error,          Outcome::interrupted};
}  // namespace

nlohmann::json cell_summary_json(const experiment::CellStats& s, std::uint64_t requested) {
  nlohmann::json counts = nlohmann::json::object();
  for (Outcome o : kAll) counts[std::string(to_string(o))] = s.count(o);
  const auto [lo, hi] = s.success_interval();
  return {
      {"trials_requested", requested},
      {"trials_done", s.done()},
      {"trials_decided", s.decided()},
      {"status_counts", counts},
      {"successes", s.successes()},
      {"success_rate", number(s.success_rate())},
      {"success_rate_ci95", {lo, hi}},
      {"iterations_to_converge",
       {{"median", number(experiment::quantile(s.iterations(), 0.5))},
        {"p90", number(experiment::quantile(s.iterations(), 0.9))}}},
      {"final_depth_error_pct",
       {{"median", number(experiment::quantile(s.depth_errors(), 0.5))},
        {"p90", number(experiment::quantile(s.depth_errors(), 0.9))}}},
      {"depth_settle_5pct", settle_json(s, 0)},
      {"depth_settle_1pct", settle_json(s, 1)},
      {"nees_mean", {{"median", number(experiment::quantile(s.nees(), 0.5))}, {"trials", s.nees().size()}}},
      {"final_true_error_norm_px",
       {{"median", number(experiment::quantile(s.true_errors(), 0.5))},
        {"p90", number(experiment::quantile(s.true_errors(), 0.9))}}},
      {"redraws", s.redraws()},
  };
}

std::vector<std::string> sweep_columns(const std::vector<experiment::SweepAxis>& axes) {
  std::vector<std::string> c = {"cell"};
  for (const auto& a : axes) c.push_back(a.key);
  for (const char* name : {"estimator_type", "trials", "done", "converged", "max_iterations", "feature_lost", "diverged",
                           "error", "interrupted", "success_rate", "success_ci95_lo", "success_ci95_hi",
                           "iterations_median", "iterations_p90", "depth_error_pct_median", "depth_error_pct_p90",
                           "depth_settled_5pct", "depth_settle_5pct_median", "depth_settled_1pct",
                           "depth_settle_1pct_median", "nees_mean_median", "final_true_error_norm_px_median",
                           "redraws"})
    c.emplace_back(name);
  return c;
}

std::string sweep_header(const std::vector<experiment::SweepAxis>& axes) {
  io::CsvRow row;
  for (const auto& name : sweep_columns(axes)) row << std::string_view(name);
  return row.end();
}

void format_sweep_row(std::size_t cell, const std::vector<nlohmann::json>& values, const std::string& estimator,
                      const experiment::CellStats& s, std::uint64_t requested, io::CsvRow& row) {
  row.clear();
  row << static_cast<std::uint64_t>(cell);
  for (const auto& v : values) row << std::string_view(v.is_string() ? v.get<std::string>() : v.dump());
  row << std::string_view(estimator) << requested << s.done();
  for (Outcome o : kAll) row << s.count(o);
  const auto [lo, hi] = s.success_interval();
  row << s.success_rate() << lo << hi << experiment::quantile(s.iterations(), 0.5)
      << experiment::quantile(s.iterations(), 0.9) << experiment::quantile(s.depth_errors(), 0.5)
      << experiment::quantile(s.depth_errors(), 0.9);
  for (int j = 0; j < 2; ++j) row << static_cast<std::uint64_t>(s.settle(j).size()) << experiment::quantile(s.settle(j), 0.5);
  row << experiment::quantile(s.nees(), 0.5) << experiment::quantile(s.true_errors(), 0.5) << s.redraws();
}

std::string config_hash(const nlohmann::json& resolved) {
  std::uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a 64 offset basis and prime
  for (unsigned char c : resolved.dump()) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return fmt::format("fnv1a64:{:016x}", h);
}

}  // namespace ibvs::experiment
