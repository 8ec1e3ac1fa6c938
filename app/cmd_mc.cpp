// ibvs mc CONFIG: Monte Carlo trials on OpenMP threads -> DIR/trials.csv, DIR/summary.json.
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
#include "ibvs/experiment/planning/draw.hpp"
#include "ibvs/sim/footprint.hpp"
#include "progress.hpp"
#include "study_commands.hpp"
#include "summary.hpp"

namespace ibvs::app {

namespace {

std::string pct(double x) { return std::isfinite(x) ? fmt::format("{:.1f} %", 100 * x) : "-"; }


}  // namespace

int run_mc(const McOptions& o, Brief* brief) {
  auto manifest = resume_manifest(o, false);
  std::string file;
  nlohmann::json j = starting_config(o, manifest, file);
  for (const auto& s : o.sets) config::apply_override(j, s, file);
  if (o.trials > 0) config::apply_override(j, fmt::format("monte_carlo.trials={}", o.trials), file);
  const Config cfg = config::parse(j, file);
  check_footprint(cfg, {.threads = o.threads, .traces = o.traces}, file, o.allow_large);
  Cluster cluster(o, cfg, {&cfg}, false, std::move(manifest));  // the folder, --shard, --resume, mpirun
  if (auto code = cluster.serve()) return *code;  // MPI ranks > 0 stop here: rank 0 speaks for the run
  if (std::string why; cfg.monte_carlo.trials > 1 && !experiment::trials_can_differ(cfg, &why))
    eprint(
               "ibvs mc: warning: the {} trials of {} cannot differ ({}): every row will repeat trial 0; "
               "for a study give a start spread, e.g. --set monte_carlo.initial_translation_sigma=0.01\n",
               cfg.monte_carlo.trials, file, why);
  install_signal_handlers();
  if (auto code = cluster.run_shard()) return *code;

  Progress bar(cfg.monte_carlo.trials, show_progress(o.quiet));
  experiment::StudyOptions so = study_options(o, bar);
  cluster.prepare(so);
  const experiment::StudyResult r = experiment::run_monte_carlo(cfg, so);
  cluster.finish();
  bar.finish();

  if (!o.quiet && o.table) oprint("{}", format_mc_summary(cfg.name, cfg.estimator_type, r));
  if (brief) {
    brief->kind = "mc";
    brief->text = fmt::format("{} trials, success {}{}", r.done, pct(r.cells[0].success_rate()), r.partial ? ", partial" : "");
  }
  return run_exit_code("mc", r, cluster.folder());
}

void setup_mc(CLI::App& app, int& exit_code, const std::string& command_line) {
  auto o = std::make_shared<McOptions>();
  o->command_line = command_line;
  CLI::App* sub = app.add_subcommand("mc", "Monte Carlo trials in parallel -> DIR/trials.csv and DIR/summary.json");
  sub->add_option("config", o->config,
                  "Experiment config (JSON), with an optional monte_carlo block (not needed with --resume DIR)")
      ->check(CLI::ExistingFile);
  add_study_options(sub, *o,
                    {"Number of trials (default: monte_carlo.trials, else 100)",
                     "OpenMP threads (default: OMP_NUM_THREADS or every core)",
                     "Override a config key, e.g. --set monte_carlo.point_sigma=0.005 (repeatable)",
                     "Also write DIR/traces/trial_NNNNN.csv for every trial"});
  sub->footer(
      "Examples:\n"
      "  ibvs mc configs/mc/four-points-mc.json --threads 2\n"
      "  ibvs mc configs/mc/four-points-mc.json --trials 10000 --set estimator.type=desired --out /tmp/mc\n"
      "trials.csv is byte-identical for any --threads: trial k draws only from the streams of (seed, k);\n"
      "`ibvs run CONFIG --trial K` replays trial K alone. Ctrl-C once: running trials finish, files are\n"
      "complete, summary.json says partial; twice: running trials stop at once (status interrupted).\n"
      "Exit status: 0 done; 1 the run started and did not finish (interrupted, a write failed, every trial\n"
      "failed); 2 nothing was run (bad command line, bad config, output folder refused). docs/results.md.\n" +
      cluster_help());
  sub->callback([o, &exit_code] { exit_code = guarded([&] { return run_mc(*o); }); });
}

}  // namespace ibvs::app
