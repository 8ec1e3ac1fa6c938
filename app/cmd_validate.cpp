// ibvs validate CONFIG: check a config, report every problem, run nothing.
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "common.hpp"
#include "ibvs/experiment/engines/study.hpp"
#include "ibvs/scenario/config.hpp"

namespace ibvs::app {

namespace {

struct ValidateOptions {
  std::string config;
  std::vector<std::string> sets;
};

/// Failing sweep cells reported by name before the rest are only counted.
constexpr std::size_t kFailingCellsShown = 5;

int run_validate(const ValidateOptions& o) {
  const Config cfg = config::load(o.config, o.sets);
  // Each sweep cell is a config of its own: parse every one, as ibvs sweep will (ConfigError: exit 2).
  std::string cells;
  if (!cfg.sweep.axes.empty())
    cells = fmt::format(", {} sweep cells", experiment::expand_sweep(cfg, kFailingCellsShown).size());
  oprint("{}: ok ({} points, estimator \"{}\", interaction {}{})\n", o.config, cfg.points.cols(),
         cfg.estimator_type, cfg.resolved.value("/control/interaction"_json_pointer, std::string("current")), cells);
  return kOk;
}

}  // namespace

void setup_validate(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ValidateOptions>();
  CLI::App* sub = app.add_subcommand("validate", "Check a config and print every problem found; runs nothing");
  sub->add_option("config", o->config, "Experiment config (JSON)")->required();
  sub->add_option("-s,--set", o->sets, "Override a config key before checking (repeatable)");
  sub->footer(
      "Examples:\n"
      "  ibvs validate configs/visp-tutorial.json\n"
      "  ibvs validate my.json --set estimator.type=gpf --set estimator.particles=500\n"
      "A config with a sweep block is checked cell by cell (each cell's resolved config is parsed, as\n"
      "ibvs sweep does); the first 5 failing cells are named by their values, the others counted.\n"
      "Exit status: 0 valid, 2 problems found (one line each: FILE: /key/path: message).");
  sub->callback([o, &exit_code] { exit_code = guarded([&] { return run_validate(*o); }); });
}

}  // namespace ibvs::app
