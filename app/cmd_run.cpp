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
#include "ibvs/experiment/planning/draw.hpp"
#include "ibvs/sim/footprint.hpp"
#include "ibvs/experiment/records/result_folder.hpp"
#include "ibvs/sim/trial.hpp"
#include "study_commands.hpp"
#include "summary.hpp"
#include "validators.hpp"
#include "version.hpp"
#include "watch.hpp"

namespace ibvs::app {

int run_run(const RunOptions& o, Brief* brief) {
  const Config cfg = config::load(o.config, o.sets);
  check_footprint(cfg, {.threads = 1, .traces = true, .keep_trial_stats = false}, o.config, o.allow_large);
  experiment::ResultFolder folder(default_out_dir(o.config, o.out));  // locked for the run
  folder.claim(o.force);
  io::AtomicFile out(folder / "trace.csv", true);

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
  if (!o.quiet) fmt::print("{}", format_run_summary(sum, color_enabled(stdout, o.no_color)));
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
  sub->add_option("config", o->config, "Experiment config (JSON)")->required()->check(CLI::ExistingFile);
  sub->add_option("-o,--out", o->out, "Output folder (default: results/<config name>)");
  sub->add_option("-s,--set", o->sets, "Override a config key, e.g. --set control.gain=0.8 (repeatable)");
  sub->add_flag("-f,--force", o->force, "Replace an earlier result in DIR (every file ibvs wrote there, nothing else)");
  sub->add_flag("-q,--quiet", o->quiet, "Print nothing on success");
  sub->add_option("--trial", o->trial, "Run trial K of `ibvs mc` on this config: its drawn start and its random stream (seed, K)")
      ->check(integer_in(0, static_cast<long long>(experiment::kMaxTrialIndex)));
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
  sub->callback([o, &exit_code] { exit_code = guarded([&] { return run_run(*o); }); });
}

}  // namespace ibvs::app
