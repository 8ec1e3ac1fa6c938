// ibvs merge DIR... --out OUT: joins the folders of `--shard K/N` runs into the
// files one unsharded run writes (trials.csv, summary.json, sweep.csv).
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "study_commands.hpp"
#include "common.hpp"
#include "ibvs/scenario/config.hpp"
#include "ibvs/experiment/records/result_folder.hpp"
#include "ibvs/experiment/engines/resume.hpp"
#include "ibvs/experiment/records/manifest.hpp"
#include "ibvs/experiment/engines/study.hpp"
#include "ibvs/io/atomic_file.hpp"
#include "ibvs/io/dir.hpp"
#include "ibvs/experiment/records/summary.hpp"
#include "version.hpp"

namespace ibvs::app {

namespace fs = std::filesystem;

namespace {

struct MergeOptions {
  std::vector<std::string> dirs;
  std::string out;
  bool force = false;
  bool quiet = false;
  std::string command_line;  // as typed, for summary.json
};

std::string command_of(const experiment::Manifest& m) { return m.kind == "sweep" ? "sweep" : "mc"; }

int run_merge(const MergeOptions& o) {
  std::error_code ec;
  for (const auto& d : o.dirs)
    if (fs::weakly_canonical(d, ec) == fs::weakly_canonical(o.out, ec))
      throw io::OutputError(fmt::format("--out {} is one of the shard folders; merge into another folder", o.out));
  std::vector<experiment::Manifest> ms;
  for (const auto& d : o.dirs) {
    if (const auto pid = experiment::live_holder(d))
      throw io::OutputError(fmt::format("{}: the shard is still running (ibvs pid {} holds the folder); merge once it "
                                        "has ended",
                                        d, *pid));
    ms.push_back(experiment::read_manifest(d));  // checks the manifest whole
  }
  const experiment::Manifest& first = ms[0];
  for (std::size_t i = 1; i < ms.size(); ++i) {
    if (ms[i].config_hash != first.config_hash) {
      const auto diff = experiment::first_difference(ms[i].resolved, first.resolved, o.dirs[i], o.dirs[0]);
      throw io::OutputError(fmt::format("{} and {} are runs of different configs ({}): shards of different configs "
                                        "cannot be merged",
                                        o.dirs[i], o.dirs[0],
                                        diff.value_or("config hash " + ms[i].config_hash + " vs " + first.config_hash)));
    }
    if (ms[i].shard.count != first.shard.count)
      throw io::OutputError(fmt::format("{} is shard {} but {} is shard {}: all must split the run into as many shards",
                                        o.dirs[i], experiment::to_string(ms[i].shard), o.dirs[0],
                                        experiment::to_string(first.shard)));
  }
  const std::uint64_t n = first.shard.count;
  std::map<std::uint64_t, std::size_t> by_index;
  for (std::size_t i = 0; i < ms.size(); ++i) {
    const auto [it, fresh] = by_index.emplace(ms[i].shard.index, i);
    if (!fresh)
      throw io::OutputError(fmt::format("shard {} is given twice: {} and {}", experiment::to_string(ms[i].shard),
                                        o.dirs[it->second], o.dirs[i]));
  }
  std::string missing, given;
  for (std::uint64_t k = 0; k < n; ++k)
    (by_index.count(k) ? given : missing) += fmt::format("{}{}/{}", (by_index.count(k) ? given : missing).empty() ? "" : ", ", k, n);
  if (!missing.empty())
    throw io::OutputError(fmt::format("missing shard {} (given: {}); run {} {} CONFIG --shard K/N --out DIR for each "
                                      "and pass its folder too",
                                      missing, given, experiment::shell_word(experiment::command_name()),
                                      command_of(first)));

  // Every shard complete, and holding only its own trials.
  std::vector<fs::path> files;
  for (const auto& [k, i] : by_index) {
    const fs::path trials = fs::path(o.dirs[i]) / "trials.csv";
    const experiment::Plan plan(ms[i].trials_per_cell, ms[i].shard);
    const std::string finish =
        fmt::format("finish it with\n  {} {} --resume {}", experiment::shell_word(experiment::command_name()),
                    command_of(ms[i]), experiment::shell_word(o.dirs[i]));
    if (io::entry_type(trials).empty())
      throw io::OutputError(fmt::format("{}: shard {} has no trials.csv: it was stopped before it finished; {}",
                                        o.dirs[i], experiment::to_string(ms[i].shard), finish));
    // Its rows as the shard wrote them: the digest its manifest recorded when trials.csv was committed.
    experiment::verify_rows(o.dirs[i], ms[i], true);
    const experiment::ExistingRows rows(plan, {trials}, first.kind == "sweep", true);
    if (rows.missing() > 0)
      throw io::OutputError(fmt::format("{}: shard {} holds {} of its {} trials; {}", o.dirs[i],
                                        experiment::to_string(ms[i].shard), rows.present(), plan.size(), finish));
    if (!ms[i].rows->complete)
      throw io::OutputError(fmt::format("{}: shard {} did not finish (its manifest records it as incomplete); {}",
                                        o.dirs[i], experiment::to_string(ms[i].shard), finish));
    files.push_back(trials);
  }

  // The config from the manifest: merging needs neither the config file nor its folder.
  const Config base = config::parse(first.resolved, first.config_file);
  if (experiment::config_hash(base.resolved) != first.config_hash)
    throw io::OutputError(fmt::format("{}/manifest.json: its resolved_config does not read back to its config_hash {}",
                                      o.dirs[0], first.config_hash));
  const bool sweep = first.kind == "sweep";
  std::vector<experiment::Cell> cells;
  std::vector<const Config*> cfgs = {&base};
  if (sweep) {
    cells = experiment::expand_sweep(base);
    cfgs.clear();
    for (const auto& c : cells) cfgs.push_back(&c.cfg);
  }
  const experiment::Plan whole(first.trials_per_cell);
  if (cfgs.size() != whole.cells())
    throw io::OutputError(fmt::format("{}/manifest.json: {} cells listed, the config has {}", o.dirs[0], whole.cells(),
                                      cfgs.size()));
  experiment::ExistingRows all(whole, files, sweep, true);

  experiment::ResultFolder folder(o.out);  // locked while merging
  folder.claim(o.force);
  experiment::StudyOptions so;
  so.out = o.out;
  so.folder = &folder;
  so.threads = 1;
  so.ibvs_version = version();
  so.command_line = o.command_line;
  so.engine = experiment::replay_engine(whole, all);
  so.manifest = experiment::make_manifest(base, cfgs, sweep, {});
  const experiment::StudyResult r =
      sweep ? experiment::run_sweep(base, cells, so) : experiment::run_monte_carlo(base, so);
  if (!o.quiet) {
    std::string written;
    for (const auto& p : r.written) written += (written.empty() ? "" : ", ") + p.string();
    oprint("{}: merged {} shards, {} trials, {} converged -> {}\n", base.name, n, r.done, r.successes, written);
  }
  return kOk;
}

}  // namespace

void setup_merge(CLI::App& app, int& exit_code, const std::string& command_line) {
  auto o = std::make_shared<MergeOptions>();
  o->command_line = command_line;
  CLI::App* sub = app.add_subcommand("merge", "Join the folders of --shard K/N runs into one mc or sweep result");
  sub->add_option("dirs", o->dirs, "The shard folders (each holds manifest.json and trials.csv)")
      ->required()->check(CLI::ExistingDirectory);
  check_out_folder(sub->add_option("-o,--out", o->out, "Output folder for trials.csv, summary.json (and sweep.csv)")->required());
  sub->add_flag("-f,--force", o->force, "Overwrite existing results in OUT");
  sub->add_flag("-q,--quiet", o->quiet, "Print nothing on success");
  sub->footer(
      "Examples:\n"
      "  for k in 0 1 2 3; do ibvs mc CONFIG --shard $k/4 --out shards/$k; done\n"
      "  ibvs merge shards/0 shards/1 shards/2 shards/3 --out merged\n"
      "The same split as a Slurm job array: share/scripts/slurm-array.sh.\n"
      "Checks that every folder is a shard of the same config (its hash), that none is missing, duplicated,\n"
      "incomplete or edited (each trials.csv against the SHA-256 its manifest recorded); the merged files equal\n"
      "those of the unsharded run (summary.json up to its timing fields, ibvs_version and command_line). Folder rules: docs/results.md.\n"
      "Exit status: 0 merged; 1 a write failed; 2 nothing merged (shards that do not fit together, bad command\n"
      "line, output folder refused).");
  sub->callback([o, &exit_code] { exit_code = guarded([&] { return run_merge(*o); }); });
}

}  // namespace ibvs::app
