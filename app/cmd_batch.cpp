// ibvs batch CONFIG... | DIR: runs each config (a run, an mc or a sweep, as the
// config says) into DIR/<name>/, goes on past failures, prints a table.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "commands.hpp"
#include "common.hpp"
#include "ibvs/scenario/config.hpp"
#include "ibvs/experiment/records/result_folder.hpp"
#include "ibvs/io/atomic_file.hpp"
#include "ibvs/io/trace_writer.hpp"
#include "ibvs/sim/footprint.hpp"
#include "ibvs/sim/trial.hpp"
#include "study_commands.hpp"

namespace ibvs::app {

namespace {

namespace fs = std::filesystem;

struct BatchOptions {
  std::vector<std::string> inputs;
  std::string out = "results/batch";
  std::vector<std::string> sets;
  int threads = 0;
  bool force = false;
  bool quiet = false;
};

/// A config without monte_carlo or sweep blocks: one trial into DIR/trace.csv.
int run_single(const std::string& file, const std::vector<std::string>& sets, const fs::path& dir, bool force,
               Brief& brief) {
  const Config cfg = config::load(file, sets);
  check_footprint(cfg, {.threads = 1, .traces = true, .keep_trial_stats = false}, file, false);
  experiment::ResultFolder folder(dir);  // locked for the run
  folder.claim(force);
  io::AtomicFile out(folder / "trace.csv", true);
  Workspace ws(cfg);
  const TrialSetup setup = TrialSetup::nominal(cfg);
  io::TraceCsvWriter writer(out, ws);
  const TrialResult r = run_trial(cfg, ws, setup, &writer, &stop_requested());
  out.commit();
  brief.text = fmt::format("{} after {} iterations{}", to_string(r.status), r.iterations,
                           r.reason.empty() ? "" : " - " + r.reason);
  return r.status == Status::interrupted ? kFailure : kOk;
}

/// Every *.json of a folder (sorted), or the file itself.
std::vector<std::string> expand_inputs(const std::vector<std::string>& inputs) {
  std::vector<std::string> files;
  for (const auto& in : inputs) {
    std::error_code ec;
    if (fs::is_directory(in, ec)) {
      std::vector<std::string> found;
      for (const auto& e : fs::directory_iterator(in, ec))
        if (e.is_regular_file() && e.path().extension() == ".json") found.push_back(e.path().string());
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else {
      files.push_back(in);
    }
  }
  return files;
}

int run_batch(const BatchOptions& o) {
  const std::vector<std::string> files = expand_inputs(o.inputs);
  if (files.empty()) {
    fmt::print(stderr, "ibvs batch: no .json configs in {}\n", fmt::join(o.inputs, " "));
    return kBadInput;
  }
  install_signal_handlers();
  struct Entry {
    std::string file, dir, kind = "-", status = "skipped", text;
    double wall = 0;
  };
  std::vector<Entry> entries;
  std::map<std::string, int> used;  // subfolder names, made unique
  int failed = 0;
  for (const auto& file : files) {
    Entry e;
    e.file = file;
    std::string name = fs::path(file).stem().string();
    if (int n = used[name]++; n > 0) name += fmt::format("-{}", n + 1);
    e.dir = (fs::path(o.out) / name).string();
    if (stop_requested().load()) {
      entries.push_back(e);
      ++failed;
      continue;
    }
    if (!o.quiet) fmt::print(stderr, "== {} -> {}\n", file, e.dir);
    Brief brief;
    const auto t0 = std::chrono::steady_clock::now();
    const int code = guarded([&] {
      if (!fs::is_regular_file(file)) throw std::runtime_error(fmt::format("{}: no such file", file));
      const nlohmann::json j = config::read_json(file);
      McOptions mo;
      mo.config = file;
      mo.out = e.dir;
      mo.sets = o.sets;
      mo.threads = o.threads;
      mo.force = o.force;
      mo.quiet = o.quiet;
      mo.table = false;
      if (j.is_object() && j.contains("sweep")) {
        SweepOptions so;
        static_cast<McOptions&>(so) = mo;
        return run_sweep(so, &brief);
      }
      if (j.is_object() && j.contains("monte_carlo")) return run_mc(mo, &brief);
      brief.kind = "run";
      return run_single(file, o.sets, e.dir, o.force, brief);
    });
    e.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    e.kind = brief.kind.empty() ? "-" : brief.kind;
    e.text = brief.text;
    e.status = code == kOk ? "ok" : stop_requested().load() ? "interrupted" : "failed";
    if (code != kOk) ++failed;
    entries.push_back(std::move(e));
  }

  std::size_t wf = 6, wd = 6;
  for (const auto& e : entries) wf = std::max(wf, e.file.size()), wd = std::max(wd, e.dir.size());
  fmt::print("{:<{}}  {:<5}  {:<11}  {:>8}  {:<{}}  {}\n", "config", wf, "kind", "status", "time", "folder", wd, "result");
  for (const auto& e : entries)
    fmt::print("{:<{}}  {:<5}  {:<11}  {:>8}  {:<{}}  {}\n", e.file, wf, e.kind, e.status,
               e.status == "skipped" ? "-" : fmt::format("{:.2f} s", e.wall), e.dir, wd, e.text);
  fmt::print("{} of {} configs ok\n", entries.size() - static_cast<std::size_t>(failed), entries.size());
  return failed ? kFailure : kOk;
}

}  // namespace

void setup_batch(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<BatchOptions>();
  CLI::App* sub = app.add_subcommand("batch", "Run several configs (run, mc or sweep, as each says) into DIR/<name>/");
  sub->add_option("configs", o->inputs, "Configs, or folders whose *.json are all run")->required();
  sub->add_option("-o,--out", o->out, "Parent folder of the results (default: results/batch)");
  sub->add_option("-s,--set", o->sets, "Override a key in every config (repeatable)");
  sub->add_option("-j,--threads", o->threads, "OpenMP threads of each mc or sweep")->check(CLI::Range(1, 4096));
  sub->add_flag("-f,--force", o->force, "Overwrite existing results");
  sub->add_flag("-q,--quiet", o->quiet, "Only the final table");
  sub->footer(
      "Examples:\n"
      "  ibvs batch configs/ configs/mc/ --out results/batch\n"
      "  ibvs batch configs/visp-tutorial.json configs/mc/four-points-mc.json --set seed=7 --threads 2\n"
      "A config with a sweep block runs as `ibvs sweep`, one with a monte_carlo block as `ibvs mc`,\n"
      "any other as `ibvs run`. A failing config is reported and the batch goes on.\n"
      "Exit status: 0 all done, 1 any config failed or the batch was interrupted, 2 bad command line.");
  sub->callback([o, &exit_code] { exit_code = guarded([&] { return run_batch(*o); }); });
}

}  // namespace ibvs::app
