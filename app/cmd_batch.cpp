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
#include "ibvs/config/diagnostics.hpp"
#include "ibvs/scenario/config.hpp"
#include "ibvs/experiment/records/result_folder.hpp"
#include "ibvs/io/atomic_file.hpp"
#include "ibvs/io/trace_writer.hpp"
#include "ibvs/sim/footprint.hpp"
#include "ibvs/sim/trial.hpp"
#include "out_folder.hpp"
#include "study_commands.hpp"
#include "validators.hpp"

namespace ibvs::app {

namespace {

namespace fs = std::filesystem;

struct BatchOptions {
  std::vector<std::string> inputs;
  std::string out;  // empty: results/<the input>/batch (several inputs: results/batch)
  std::vector<std::string> sets;
  int threads = 0;
  bool force = false;
  bool quiet = false;
  std::string command_line;  // as typed, for each member's run.json / summary.json
};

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

}  // namespace

std::vector<std::string> member_names(const std::vector<std::string>& files) {
  // Compared as absolute paths without . and .., so that two spellings of one file are one file.
  std::vector<fs::path> abs;
  for (const auto& f : files) abs.push_back(fs::absolute(f).lexically_normal());
  std::vector<std::string> names(files.size());
  std::map<std::string, std::vector<std::size_t>> by_stem;
  for (std::size_t i = 0; i < files.size(); ++i) by_stem[abs[i].stem().string()].push_back(i);
  for (const auto& [stem, group] : by_stem) {
    // The parent folders of each, nearest first.
    std::vector<std::vector<std::string>> parents;
    std::size_t depth = 0;
    for (std::size_t i : group) {
      std::vector<std::string> p;
      for (fs::path d = abs[i].parent_path(); d.has_relative_path(); d = d.parent_path()) p.push_back(d.filename().string());
      depth = std::max(depth, p.size());
      parents.push_back(std::move(p));
    }
    // The fewest parents (the same number for the whole group) that tell them apart.
    for (std::size_t k = 0; k <= depth; ++k) {
      std::vector<std::string> cand;
      for (const auto& p : parents) {
        std::string name = stem;
        for (std::size_t j = 0; j < k && j < p.size(); ++j) name = p[j] + "-" + name;
        cand.push_back(std::move(name));
      }
      std::vector<std::string> sorted = cand;
      std::sort(sorted.begin(), sorted.end());
      if (std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end() || k == depth) {
        for (std::size_t g = 0; g < group.size(); ++g) names[group[g]] = cand[g];
        break;
      }
    }
  }
  std::map<std::string, std::size_t> seen;
  for (std::size_t i = 0; i < files.size(); ++i)
    if (auto [it, fresh] = seen.emplace(names[i], i); !fresh)
      throw config::ConfigError(files[i], {{"", abs[it->second] == abs[i]
                                                   ? fmt::format("given twice to ibvs batch ({} and {})", files[it->second], files[i])
                                                   : fmt::format("its result folder name {} is also that of {}; rename one",
                                                                 names[i], files[it->second])}});
  return names;
}

namespace {

int run_batch(const BatchOptions& o) {
  const std::vector<std::string> files = expand_inputs(o.inputs);
  if (files.empty()) {
    eprint("ibvs batch: no .json configs in {}\n", fmt::join(o.inputs, " "));
    return kBadInput;
  }
  const std::vector<std::string> names = member_names(files);  // before anything runs: a clash runs nothing
  std::string parent = o.out;
  if (parent.empty()) {  // results/<folder or file>/batch[+--set ...], so that two batches never share members
    const fs::path one = o.inputs.size() == 1 ? fs::path(o.inputs[0]) : fs::path();
    const std::string stem = one.empty() ? "" : (one.has_filename() ? one : one.parent_path()).stem().string();
    parent = (o.inputs.size() == 1 && !stem.empty() && stem != "." ? default_folder(stem, "batch", o.sets)
                                                                     : fs::path("results") / "batch")
                 .string();
  }
  install_signal_handlers();
  struct Entry {
    std::string file, dir, kind = "-", status = "skipped", text;
    double wall = 0;
  };
  std::vector<Entry> entries;
  int failed = 0;
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::string& file = files[i];
    Entry e;
    e.file = file;
    e.dir = (fs::path(parent) / names[i]).string();
    if (stop_requested().load()) {
      entries.push_back(e);
      ++failed;
      continue;
    }
    if (!o.quiet) eprint("== {} -> {}\n", file, e.dir);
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
      mo.command_line = o.command_line;
      if (j.is_object() && j.contains("sweep")) {
        SweepOptions so;
        static_cast<McOptions&>(so) = mo;
        return run_sweep(so, &brief);
      }
      if (j.is_object() && j.contains("monte_carlo")) return run_mc(mo, &brief);
      RunOptions ro;
      ro.config = file;
      ro.out = e.dir;
      ro.sets = o.sets;
      ro.force = o.force;
      ro.quiet = true;  // the batch prints its own table
      ro.command_line = o.command_line;
      return run_run(ro, &brief);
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
  oprint("{:<{}}  {:<5}  {:<11}  {:>8}  {:<{}}  {}\n", "config", wf, "kind", "status", "time", "folder", wd, "result");
  for (const auto& e : entries)
    oprint("{:<{}}  {:<5}  {:<11}  {:>8}  {:<{}}  {}\n", e.file, wf, e.kind, e.status,
               e.status == "skipped" ? "-" : fmt::format("{:.2f} s", e.wall), e.dir, wd, e.text);
  oprint("{} of {} configs ok\n", entries.size() - static_cast<std::size_t>(failed), entries.size());
  return failed ? kFailure : kOk;
}

}  // namespace

void setup_batch(CLI::App& app, int& exit_code, const std::string& command_line) {
  auto o = std::make_shared<BatchOptions>();
  o->command_line = command_line;
  CLI::App* sub = app.add_subcommand("batch", "Run several configs (run, mc or sweep, as each says) into DIR/<config name>/");
  sub->add_option("configs", o->inputs, "Configs, or folders whose *.json are all run")->required();
  check_out_folder(sub->add_option("-o,--out", o->out,
                                   "Parent folder of the results (default: results/<input>/batch, e.g. results/paper/batch "
                                   "for configs/paper/; results/batch for several inputs)"));
  sub->add_option("-s,--set", o->sets, "Override a key in every config (repeatable)");
  sub->add_option("-j,--threads", o->threads, "OpenMP threads of each mc or sweep")->check(integer_in(1, 4096));
  sub->add_flag("-f,--force", o->force, "Overwrite existing results");
  sub->add_flag("-q,--quiet", o->quiet, "Only the final table");
  sub->footer(
      "Examples:\n"
      "  ibvs batch configs/ configs/mc/ --out results/batch\n"
      "  ibvs batch configs/visp-tutorial.json configs/mc/four-points-mc.json --set seed=7 --threads 2\n"
      "A config with a sweep block runs as `ibvs sweep`, one with a monte_carlo block as `ibvs mc`,\n"
      "any other as `ibvs run`. A failing config is reported and the batch goes on.\n"
      "Each config's folder is named after its file, whatever the order of the arguments: DIR/<stem>/\n"
      "(configs/visp-tutorial.json -> DIR/visp-tutorial); configs that share a stem get the fewest parent folders that tell\n"
      "them apart (a/ekf.json, b/ekf.json -> DIR/a-ekf, DIR/b-ekf). A file given twice runs nothing (exit 2).\n"
      "`ibvs show DIR` lists the members and prints each summary again.\n"
      "Exit status: 0 all done, 1 any config failed or the batch was interrupted, 2 bad command line.");
  sub->callback([o, &exit_code] { exit_code = guarded([&] { return run_batch(*o); }); });
}

}  // namespace ibvs::app
