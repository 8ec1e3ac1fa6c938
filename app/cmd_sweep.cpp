// ibvs sweep CONFIG --vary KEY=V1,V2,...: a Monte Carlo run per cell of a grid,
// on common random numbers -> DIR/sweep.csv, DIR/trials.csv, DIR/summary.json.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cluster.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "ibvs/scenario/config.hpp"
#include "ibvs/config/diagnostics.hpp"
#include "ibvs/experiment/engines/study.hpp"
#include "ibvs/sim/footprint.hpp"
#include "progress.hpp"
#include "study_commands.hpp"
#include "summary.hpp"

namespace ibvs::app {

using json = nlohmann::json;

std::vector<std::string> split_values(const std::string& text) {
  std::vector<std::string> out;
  std::string cur;
  int depth = 0;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (quoted) {
      if (ch == '\\' && i + 1 < text.size()) cur += ch, cur += text[++i];
      else cur += ch, quoted = ch != '"';
      continue;
    }
    if (ch == '"') quoted = true;
    else if (ch == '[' || ch == '{') ++depth;
    else if (ch == ']' || ch == '}') --depth;
    if (ch == ',' && depth == 0) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  out.push_back(cur);
  return out;
}

namespace {

/// Adds each --vary to /sweep/vary (replacing an axis of the same key), so that
/// the resolved config, and its hash, hold the whole grid.
void merge_varies(json& j, const std::vector<std::string>& varies, const std::string& file) {
  for (const auto& v : varies) {
    const auto eq = v.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == v.size())
      throw config::ConfigError(file, {{"", fmt::format("--vary {}: expected KEY=V1,V2,..., e.g. noise.pixel_sigma=0,0.5,1", config::clip(v))}});
    json values = json::array();
    for (const auto& text : split_values(v.substr(eq + 1))) {
      if (text.empty()) throw config::ConfigError(file, {{"", fmt::format("--vary {}: empty value", config::clip(v))}});
      auto x = config::parse_json_value(text, file, fmt::format("--vary {}", config::clip(v)));
      values.push_back(x ? std::move(*x) : json(text));
    }
    if (!j.contains("sweep") || !j["sweep"].is_object()) j["sweep"] = json::object();
    json& vary = j["sweep"]["vary"];
    if (!vary.is_array()) vary = json::array();
    const std::string key = v.substr(0, eq);
    auto it = std::find_if(vary.begin(), vary.end(), [&](const json& a) { return a.is_object() && a.value("key", "") == key; });
    if (it != vary.end()) (*it)["values"] = values;
    else vary.push_back({{"key", key}, {"values", values}});
  }
}

std::string pct(double x) { return std::isfinite(x) ? fmt::format("{:.1f}", 100 * x) : "-"; }


}  // namespace

int run_sweep(const SweepOptions& o, Brief* brief) {
  auto manifest = resume_manifest(o, true);
  std::string file;
  json j = starting_config(o, manifest, file);
  for (const auto& s : o.sets) config::apply_override(j, s, file);
  if (o.trials > 0) config::apply_override(j, fmt::format("monte_carlo.trials={}", o.trials), file);
  merge_varies(j, o.varies, file);
  const Config base = config::parse(j, file);
  if (base.sweep.axes.empty())
    throw config::ConfigError(file, {{"/sweep", "nothing to vary: give --vary KEY=V1,V2,... or a sweep block"}});
  const std::vector<experiment::Cell> cells = experiment::expand_sweep(base);
  std::vector<const Config*> cfgs;
  for (const auto& c : cells) cfgs.push_back(&c.cfg);
  check_footprint(cfgs, {.threads = o.threads, .traces = o.traces}, file, o.allow_large);
  Cluster cluster(o, base, cfgs, true, std::move(manifest));  // the folder, --shard, --resume, mpirun
  if (auto code = cluster.serve()) return *code;
  install_signal_handlers();
  if (auto code = cluster.run_shard()) return *code;

  std::uint64_t total = 0;
  for (const auto& c : cells) total += c.cfg.monte_carlo.trials;
  Progress bar(total, show_progress(o.quiet), fmt::format("{} cells", cells.size()));
  experiment::StudyOptions so = study_options(o, bar);
  cluster.prepare(so);
  const experiment::StudyResult r = experiment::run_sweep(base, cells, so);
  cluster.finish();
  bar.finish();

  if (!o.quiet && o.table) {
    std::vector<std::string> axes;
    for (const auto& a : base.sweep.axes) axes.push_back(a.key);
    std::vector<SweepCellLabel> labels;
    for (const auto& c : cells) labels.push_back({c.values, c.cfg.estimator_type});
    oprint("{}", format_sweep_summary(base.name, axes, labels, r));
  }
  if (brief) {
    brief->kind = "sweep";
    brief->text = fmt::format("{} cells, {} trials, success {}{}", cells.size(), r.done,
                              pct(r.done ? static_cast<double>(r.successes) / static_cast<double>(r.done) : NAN),
                              r.partial ? ", partial" : "");
  }
  return run_exit_code("sweep", r, cluster.folder());
}

void setup_sweep(CLI::App& app, int& exit_code, const std::string& command_line) {
  auto o = std::make_shared<SweepOptions>();
  o->command_line = command_line;
  CLI::App* sub = app.add_subcommand("sweep", "A Monte Carlo run per cell of a parameter grid -> DIR/sweep.csv");
  sub->add_option("config", o->config,
                  "Experiment config (JSON), with optional monte_carlo and sweep blocks (not needed with --resume DIR)")
      ->check(CLI::ExistingFile);
  sub->add_option("--vary", o->varies,
                  "KEY=V1,V2,... : one axis of the grid (repeatable; replaces the sweep block's axis of that key). "
                  "Values are JSON when they parse, e.g. --vary 'estimator={\"type\":\"true\"},{\"type\":\"desired\"}'");
  add_study_options(sub, *o,
                    {"Trials per cell (default: monte_carlo.trials, else 100)",
                     "OpenMP threads shared by all cells (default: OMP_NUM_THREADS or every core)",
                     "Override a config key before the sweep applies its values (repeatable)",
                     "Also write DIR/traces/cell_CCC_trial_NNNNN.csv for every trial"});
  sub->footer(
      "Examples:\n"
      "  ibvs sweep configs/mc/estimator-sweep.json\n"
      "  ibvs sweep configs/mc/four-points-mc.json --vary noise.pixel_sigma=0,0.5,1 --vary control.gain=0.3,0.6\n"
      "Every cell uses the same seed (common random numbers); the first axis varies slowest.\n"
      "Exit status: 0 done; 1 the run started and did not finish (interrupted, a write failed, every trial\n"
      "failed); 2 nothing was run (bad command line, bad config, output folder refused). docs/results.md.\n" +
      cluster_help());
  sub->callback([o, &exit_code] { exit_code = guarded([&] { return run_sweep(*o); }); });
}

}  // namespace ibvs::app
