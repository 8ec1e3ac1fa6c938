// ibvs run CONFIG: one trial, written to DIR/trace.csv.
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "common.hpp"
#include "ibvs/scenario/config.hpp"
#include "ibvs/io/atomic_file.hpp"
#include "ibvs/io/trace_writer.hpp"
#include "ibvs/experiment/engines/study.hpp"
#include "ibvs/experiment/planning/draw.hpp"
#include "ibvs/experiment/records/manifest.hpp"
#include "ibvs/sim/footprint.hpp"
#include "ibvs/experiment/records/result_folder.hpp"
#include "ibvs/sim/trial.hpp"
#include "study_commands.hpp"
#include "summary.hpp"
#include "validators.hpp"
#include "version.hpp"
#include "out_folder.hpp"
#include "watch.hpp"

namespace ibvs::app {

namespace fs = std::filesystem;

namespace {

/// The config a run replays and the folder it writes: the CONFIG (and its
/// --set) or the study's manifest, the cell of a sweep, and the default folder.
struct Replay {
  Config cfg;
  fs::path out;
};

Config cell_of(const Config& base, long long cell, const std::string& what) {
  if (base.sweep.axes.empty())
    throw io::OutputError(fmt::format("--cell {}: {} is not a sweep (it has no /sweep/vary)", cell, what));
  std::vector<experiment::Cell> cells = experiment::expand_sweep(base);
  if (cell >= static_cast<long long>(cells.size()))
    throw io::OutputError(fmt::format("--cell {}: {} has {} cells (0 to {})", cell, what, cells.size(), cells.size() - 1));
  return std::move(cells[static_cast<std::size_t>(cell)].cfg);
}

Replay replay_of(const RunOptions& o) {
  if (o.study.empty()) {
    const Config base = config::load(o.config, o.sets);
    Config cfg = o.cell >= 0 ? cell_of(base, o.cell, o.config) : base;
    fs::path out = o.out;
    if (out.empty())  // beside the study the same command line makes (ibvs mc / ibvs sweep CONFIG --set ...)
      out = o.trial < 0 ? default_folder(o.config, "run", o.sets)
                        : replay_folder(default_folder(o.config, o.cell >= 0 ? "sweep" : "mc", o.sets), o.trial, o.cell);
    return {std::move(cfg), out};
  }
  if (!o.config.empty() || !o.sets.empty())
    throw io::OutputError("--study DIR takes the config its manifest.json records; give no CONFIG and no --set");
  if (o.trial < 0) throw io::OutputError("--study DIR replays one of its trials: give --trial K");
  const experiment::Manifest m = experiment::read_manifest(o.study);
  const Config base = config::parse(m.resolved, m.config_file);
  const bool sweep = m.kind == "sweep";
  if (sweep && o.cell < 0) throw io::OutputError(fmt::format("--study {} is a sweep: give --cell C too", o.study));
  if (!sweep && o.cell >= 0) throw io::OutputError(fmt::format("--cell: --study {} is an mc, not a sweep", o.study));
  Config cfg = sweep ? cell_of(base, o.cell, o.study) : base;
  const std::uint64_t trials = m.trials_per_cell.at(sweep ? static_cast<std::size_t>(o.cell) : 0);
  if (static_cast<std::uint64_t>(o.trial) >= trials)
    throw io::OutputError(fmt::format("--trial {}: {} has trials 0 to {}{}", o.trial, o.study, trials - 1,
                                      sweep ? fmt::format(" in cell {}", o.cell) : ""));
  return {std::move(cfg), o.out.empty() ? replay_folder(o.study, o.trial, sweep ? o.cell : -1) : fs::path(o.out)};
}

}  // namespace

int run_run(const RunOptions& o, Brief* brief) {
  const Replay replay = replay_of(o);
  const Config& cfg = replay.cfg;
  const std::string& file = o.study.empty() ? o.config : cfg.file;
  check_footprint(cfg, {.threads = 1, .traces = true, .keep_trial_stats = false}, file, o.allow_large);
  experiment::ResultFolder folder(replay.out);  // locked for the run
  folder.claim(o.force);
  io::AtomicFile out(folder.handle(), "trace.csv", true);

  Workspace ws(cfg);
  const TrialSetup setup = o.trial >= 0 ? experiment::trial_setup(cfg, static_cast<std::uint64_t>(o.trial))
                                        : TrialSetup::nominal(cfg);
  io::TraceCsvWriter writer(out, ws);
  install_signal_handlers();
  const RunOrigin origin{o.trial, version(), o.command_line, utc_now_iso8601()};
  const auto t0 = std::chrono::steady_clock::now();
  LastRowSink last(&writer);  // per-point depths of the last row, for the summary
  const TrialResult r = o.watch ? watch_trial(cfg, ws, setup, last, {color_enabled(stdout, o.no_color), o.speed})
                               : run_trial(cfg, ws, setup, &last, &stop_requested());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.commit();  // an interrupted trial (Ctrl-C, SIGTERM, SIGHUP, SIGQUIT) keeps its trace too

  // run.json says what the trace is (status "interrupted" too), so `ibvs show` can print this summary again.
  RunSummary sum = make_run_summary(cfg, r, last, wall);
  sum.files.emplace_back("trace", out.path());
  sum.files.emplace_back("record", folder / "run.json");
  folder.write_file("run.json", run_record(cfg, sum, origin, folder.dir()).dump(2) + "\n");
  if (!o.quiet) oprint("{}", format_run_summary(sum, color_enabled(stdout, o.no_color)));
  if (brief) {
    brief->kind = "run";
    brief->text = fmt::format("{} after {} iterations{}", to_string(r.status), r.iterations,
                              r.reason.empty() ? "" : " - " + r.reason);
  }
  return r.status == Status::interrupted ? kFailure : kOk;
}

void setup_run(CLI::App& app, int& exit_code, const std::string& command_line) {
  auto o = std::make_shared<RunOptions>();
  o->command_line = command_line;
  CLI::App* sub = app.add_subcommand("run", "Run one trial and write DIR/trace.csv and DIR/run.json");
  auto* config = sub->add_option("config", o->config, "Experiment config (JSON)")->check(CLI::ExistingFile);
  auto* study = sub->add_option("--study", o->study,
                                "Replay trial K (--trial) of the mc or sweep in DIR, with the config its manifest records; "
                                "written into DIR/trial_NNNNN (a sweep: --cell C, DIR/cell_CCC_trial_NNNNN)")
                    ->check(CLI::ExistingDirectory);
  config->excludes(study);
  check_out_folder(sub->add_option(
      "-o,--out", o->out,
      "Output folder (default: results/<config name>/run; with --trial K results/<config name>/mc/trial_NNNNN, "
      "beside the mc of the same command line)"));
  sub->add_option("-s,--set", o->sets, "Override a config key, e.g. --set control.gain=0.8 (repeatable)");
  sub->add_flag("-f,--force", o->force, "Replace an earlier result in DIR (every file ibvs wrote there, nothing else)");
  sub->add_flag("-q,--quiet", o->quiet, "Print nothing on success");
  sub->add_option("--trial", o->trial, "Run trial K of `ibvs mc` on this config: its drawn start and its random stream (seed, K)")
      ->check(integer_in(0, static_cast<long long>(experiment::kMaxTrialIndex)));
  sub->add_option("--cell", o->cell, "With --trial K: trial K of sweep cell C (cells numbered as in sweep.csv)")
      ->check(integer_in(0, 1000000000));
  sub->add_flag("-w,--watch", o->watch,
                "Live view on the terminal: space pause, s step, +/- speed, q quit (plain progress lines when not a terminal)");
  sub->add_option("--speed", o->speed, "Playback speed of --watch in multiples of real time (1/dt iterations/s); 0 = max")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--allow-large", o->allow_large, "Run even when the trace or the memory would exceed the limits (docs/config-limits.md)");
  sub->add_flag("--no-color", o->no_color, "No colour in the summary and the view (also: NO_COLOR=1)");
  sub->footer(
      "Examples:\n"
      "  ibvs run configs/visp-tutorial.json\n"
      "  ibvs run configs/visp-tutorial.json --set estimator.type=constant --set estimator.depth=0.75 --out /tmp/c\n"
      "  ibvs run configs/visp-tutorial.json --watch             # live view; --speed 4 plays 4x real time\n"
      "  NO_COLOR=1 ibvs run CONFIG                              # summary without colour (or --no-color)\n"
      "Exit status: 0 done; 1 interrupted or a write failed; 2 nothing was run (bad command line, bad config,\n"
      "output folder refused: an earlier result without --force, or another run using it). docs/results.md.\n"
      "DIR/run.json records the status, errors, resolved config, seed, version and command line\n"
      "(docs/file-formats.md); `ibvs show DIR` prints the summary again.");
  sub->callback([o, &exit_code] {
    exit_code = guarded([&] {
      if (o->config.empty() && o->study.empty())
        throw io::OutputError("run: expected a CONFIG file, or --study DIR --trial K");
      if (o->cell >= 0 && o->trial < 0)
        throw io::OutputError("run: --cell C replays a trial of sweep cell C: give --trial K too");
      return run_run(*o);
    });
  });
}

}  // namespace ibvs::app
