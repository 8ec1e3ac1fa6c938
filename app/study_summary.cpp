// The tables `ibvs mc` and `ibvs sweep` print at the end of a run; `ibvs show` prints them again.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "summary.hpp"

namespace ibvs::app {

namespace {
/// x formatted by f, "-" when it is not finite (an empty statistic).
std::string val(double x, const char* f = "{:.4g}") { return std::isfinite(x) ? fmt::format(fmt::runtime(f), x) : "-"; }
/// A rate as a percentage: "12.5 %" in the mc text, "12.5" in the sweep table (its header says %).
std::string pct(double x, const char* f = "{:.1f} %") { return val(100 * x, f); }
}  // namespace

std::uint64_t decided_trials(const experiment::RunTally& r) {
  std::uint64_t n = 0;
  for (const auto& c : r.cells) n += c.decided();
  return n;
}

std::string trials_done_text(const experiment::RunTally& r) {
  // A row of status interrupted has no verdict: it is not a finished trial.
  if (r.partial) return fmt::format("interrupted: {} of {} trials finished", decided_trials(r), r.total);
  return fmt::format("{} of {} trials", r.done, r.total);
}

std::string format_mc_summary(const std::string& name, const std::string& estimator, const experiment::StudyResult& r) {
  std::string out;
  using experiment::Outcome;
  const auto& s = r.cells[0];
  const auto [lo, hi] = s.success_interval();
  out += fmt::format("{}: {}, estimator {}, {} thread{}, {:.3g} s ({:.4g} trials/s)\n", name, trials_done_text(r),
             estimator, r.threads, r.threads == 1 ? "" : "s", r.wall_s,
             r.wall_s > 0 ? static_cast<double>(decided_trials(r)) / r.wall_s : 0.0);
  out += fmt::format("  success rate  {}  (95 % Wilson interval {} .. {}, {} of {})\n", pct(s.success_rate()), pct(lo),
             pct(hi), s.successes(), s.decided());
  std::string counts;
  for (Outcome o : {Outcome::converged, Outcome::max_iterations, Outcome::feature_lost, Outcome::diverged,
                    Outcome::error, Outcome::interrupted})
    if (s.count(o) || o != Outcome::interrupted)
      counts += fmt::format("{}{} {}", counts.empty() ? "" : ", ", experiment::to_string(o), s.count(o));
  out += fmt::format("  status        {}\n", counts);
  out += fmt::format("  iterations    median {}, p90 {}  (converged trials)\n", val(experiment::quantile(s.iterations(), 0.5), "{:.4g}"),
             val(experiment::quantile(s.iterations(), 0.9), "{:.4g}"));
  out += fmt::format("  depth error   median {} %, p90 {} %  (final, mean over the points)\n",
             val(experiment::quantile(s.depth_errors(), 0.5), "{:.3f}"),
             val(experiment::quantile(s.depth_errors(), 0.9), "{:.3f}"));
  for (int j = 0; j < 2; ++j)
    out += fmt::format("  depth < {} %   settled in {} of {} trials, median iteration {}\n",
               experiment::DepthMetrics::kThresholds[j], s.settle(j).size(), s.depth_errors().size(),
               val(experiment::quantile(s.settle(j), 0.5), "{:.4g}"));
  if (!s.nees().empty())
    out += fmt::format("  NEES          median {}  (about 1 when the estimated depth sigma is honest)\n",
                       val(experiment::quantile(s.nees(), 0.5)));
  out += fmt::format("  true error    median {} px, p90 {} px  (final, without pixel noise)\n",
             val(experiment::quantile(s.true_errors(), 0.5)), val(experiment::quantile(s.true_errors(), 0.9)));
  out += fmt::format("  redraws       {}\n", s.redraws());
  std::string files;
  for (const auto& p : r.written) files += (files.empty() ? "" : ", ") + p.string();
  out += fmt::format("  files         {}\n", files);
  return out;
}

std::string format_sweep_summary(const std::string& name, const std::vector<std::string>& axes,
                                 const std::vector<SweepCellLabel>& cells, const experiment::StudyResult& r) {
  std::string out;
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> head = {"cell"};
  for (const auto& a : axes) head.push_back(a);
  for (const char* h : {"type", "done", "success %", "95 % interval", "iter med", "iter p90", "depth % med", "depth % p90", "<1 % at", "true px"})
    head.emplace_back(h);
  rows.push_back(head);
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const auto& s = r.cells[c];
    std::vector<std::string> row = {fmt::format("{}", c)};
    for (const auto& v : cells[c].values) row.push_back(v.is_string() ? v.get<std::string>() : v.dump());
    const auto [lo, hi] = s.success_interval();
    row.push_back(cells[c].estimator);
    row.push_back(fmt::format("{}/{}", s.decided(), r.requested[c]));  // an interrupted row is not done
    row.push_back(pct(s.success_rate(), "{:.1f}"));
    row.push_back(fmt::format("{} .. {}", pct(lo, "{:.1f}"), pct(hi, "{:.1f}")));
    row.push_back(val(experiment::quantile(s.iterations(), 0.5), "{:.4g}"));
    row.push_back(val(experiment::quantile(s.iterations(), 0.9), "{:.4g}"));
    row.push_back(val(experiment::quantile(s.depth_errors(), 0.5), "{:.3f}"));
    row.push_back(val(experiment::quantile(s.depth_errors(), 0.9), "{:.3f}"));
    row.push_back(val(experiment::quantile(s.settle(1), 0.5), "{:.4g}"));  // median over the trials that settled
    row.push_back(val(experiment::quantile(s.true_errors(), 0.5), "{:.3g}"));
    rows.push_back(std::move(row));
  }
  std::vector<std::size_t> w(head.size(), 0);
  for (const auto& row : rows)
    for (std::size_t i = 0; i < row.size(); ++i) w[i] = std::max(w[i], std::min<std::size_t>(row[i].size(), 40));
  out += fmt::format("{}: {} cells, {}, {} thread{}, {:.3g} s ({:.4g} trials/s)\n", name, cells.size(),
             trials_done_text(r), r.threads, r.threads == 1 ? "" : "s", r.wall_s,
             r.wall_s > 0 ? static_cast<double>(decided_trials(r)) / r.wall_s : 0.0);
  for (const auto& row : rows) {
    std::string line = " ";
    for (std::size_t i = 0; i < row.size(); ++i) line += fmt::format(" {:<{}}", row[i], w[i]);
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out += fmt::format("{}\n", line);
  }
  std::string files;
  for (const auto& p : r.written) files += (files.empty() ? "" : ", ") + p.string();
  out += fmt::format("  files: {}\n", files);
  return out;
}

}  // namespace ibvs::app
