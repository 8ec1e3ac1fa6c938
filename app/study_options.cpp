// What `ibvs mc` and `ibvs sweep` share: their options and how a run's end is reported.
#include <algorithm>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cluster.hpp"
#include "out_folder.hpp"
#include "common.hpp"
#include "progress.hpp"
#include "study_commands.hpp"
#include "summary.hpp"
#include "validators.hpp"
#include "version.hpp"

namespace ibvs::app {

void add_study_options(CLI::App* sub, McOptions& o, const StudyHelp& help) {
  sub->add_option("-n,--trials", o.trials, help.trials)->check(integer_in(1, 1000000000));
  sub->add_option("-j,--threads", o.threads, help.threads)->check(integer_in(1, 4096));
  check_out_folder(sub->add_option(
      "-o,--out", o.out,
      "Output folder (default: results/<config name>/mc or /sweep, with +KEY=VALUE for each --set, --vary, --trials "
      "and --shard, e.g. results/four-points-mc/mc+control.gain=0.8)"));
  sub->add_option("-s,--set", o.sets, help.set);
  sub->add_flag("--traces", o.traces, help.traces);
  sub->add_flag("-f,--force", o.force, "Replace an earlier result in DIR (every file ibvs wrote there, nothing else)");
  sub->add_flag("--allow-large", o.allow_large, "Run even when the traces or the memory would exceed the limits (docs/config-limits.md)");
  sub->add_flag("-q,--quiet", o.quiet, "No progress line and no table");
  add_cluster_options(sub, o);
}

void check_out_folder(CLI::Option* out) {
  out->check(CLI::Validator(
      [](std::string& s) {
        return s.empty() ? std::string("an empty folder name; give a folder, e.g. --out results/x (or leave --out out "
                                       "for the default)")
                         : std::string();
      },
      "FOLDER", "folder name"));
}

std::filesystem::path study_folder(const McOptions& o, bool sweep) {
  if (!o.out.empty()) return o.out;
  std::vector<std::string> changes = o.sets;
  if (sweep) changes.insert(changes.end(), o.varies.begin(), o.varies.end());
  if (o.trials > 0) changes.push_back(fmt::format("trials={}", o.trials));
  if (!o.shard.empty()) {
    std::string s = o.shard;
    std::replace(s.begin(), s.end(), '/', '-');
    changes.push_back("shard=" + s);
  }
  return default_folder(o.config, sweep ? "sweep" : "mc", changes);
}

experiment::StudyOptions study_options(const McOptions& o, Progress& bar) {
  experiment::StudyOptions so;
  so.out = o.out;  // the Cluster sets the folder (prepare)
  so.force = o.force;
  so.traces = o.traces;
  so.ibvs_version = version();
  so.command_line = o.command_line;
  so.threads = o.threads;
  so.stop = &stop_requested();
  so.hard_stop = &hard_stop();
  so.progress = [&bar](std::uint64_t done, std::uint64_t, std::uint64_t ok) { bar.update(done, ok); };
  return so;
}

int run_exit_code(const std::string& what, const experiment::RunTally& r, const experiment::ResultFolder& folder) {
  if (r.partial) {
    const std::string cmd = folder.resume_command();
    const std::uint64_t finished = decided_trials(r);
    const std::uint64_t interrupted = r.done - finished;
    eprint("ibvs {}: interrupted: {} of {} trials finished{}; the rows are kept in {}{}\n", what, finished,
               r.total,
               interrupted ? fmt::format(" ({} stopped mid-trial, run again by a resume)", interrupted) : "",
               folder.dir().string(), cmd.empty() ? "" : "; finish the run with\n  " + cmd);
    return kFailure;
  }
  if (r.done > 0 && r.errors == r.done) {
    eprint("ibvs {}: every one of the {} trials failed (status error), the first with: {}\n", what, r.done,
               r.first_error);
    return kFailure;
  }
  return kOk;
}

}  // namespace ibvs::app
