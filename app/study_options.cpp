// What `ibvs mc` and `ibvs sweep` share: their options and how a run's end is reported.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cluster.hpp"
#include "common.hpp"
#include "progress.hpp"
#include "study_commands.hpp"
#include "validators.hpp"
#include "version.hpp"

namespace ibvs::app {

void add_study_options(CLI::App* sub, McOptions& o, const StudyHelp& help) {
  sub->add_option("-n,--trials", o.trials, help.trials)->check(integer_in(1, 1000000000));
  sub->add_option("-j,--threads", o.threads, help.threads)->check(integer_in(1, 4096));
  sub->add_option("-o,--out", o.out, "Output folder (default: results/<config name>)");
  sub->add_option("-s,--set", o.sets, help.set);
  sub->add_flag("--traces", o.traces, help.traces);
  sub->add_flag("-f,--force", o.force, "Replace an earlier result in DIR (every file ibvs wrote there, nothing else)");
  sub->add_flag("--allow-large", o.allow_large, "Run even when the traces or the memory would exceed the limits (docs/config-limits.md)");
  sub->add_flag("-q,--quiet", o.quiet, "No progress line and no table");
  add_cluster_options(sub, o);
}

experiment::StudyOptions study_options(const McOptions& o, Progress& bar) {
  experiment::StudyOptions so;
  so.out = default_out_dir(o.config, o.out);  // the Cluster sets the folder (prepare)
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
    fmt::print(stderr, "ibvs {}: interrupted after {} of {} trials; the rows are kept in {}{}\n", what, r.done, r.total,
               folder.dir().string(), cmd.empty() ? "" : "; finish the run with\n  " + cmd);
    return kFailure;
  }
  if (r.done > 0 && r.errors == r.done) {
    fmt::print(stderr, "ibvs {}: every one of the {} trials failed (status error), the first with: {}\n", what, r.done,
               r.first_error);
    return kFailure;
  }
  return kOk;
}

}  // namespace ibvs::app
