#pragma once
// `ibvs mc` and `ibvs sweep` as functions (so that `ibvs batch` runs them too),
// and the option set-up and run report the two share (study_options.cpp).
#include <cstdint>
#include <string>
#include <vector>

#include "ibvs/experiment/engines/study.hpp"

namespace CLI {
class App;
}

namespace ibvs::app {

class Progress;

struct McOptions {
  std::string config;   // empty with --resume DIR alone: the manifest's config
  std::string out;
  std::vector<std::string> sets;
  long long trials = 0;  // 0: monte_carlo.trials of the config
  bool allow_large = false;  // --allow-large: past the trace and memory limits (sim/footprint.hpp)
  int threads = 0;       // 0: OMP_NUM_THREADS or every core
  bool traces = false;
  bool force = false;
  bool quiet = false;   // no progress line, no table
  bool table = true;    // print the table (batch prints its own)
  std::string shard;    // --shard K/N (cluster.hpp)
  std::string resume;   // --resume DIR (cluster.hpp)
};

struct SweepOptions : McOptions {
  std::vector<std::string> varies;  // --vary KEY=V1,V2,...
};

/// What batch shows of a run: a one-line result.
struct Brief {
  std::string kind;  // run, mc, sweep
  std::string text;
};

int run_mc(const McOptions& o, Brief* brief = nullptr);
int run_sweep(const SweepOptions& o, Brief* brief = nullptr);

/// The --help text of the options that differ in wording between mc and sweep.
struct StudyHelp {
  const char* trials;
  const char* threads;
  const char* set;
  const char* traces;
};
/// --trials, --threads, --out, --set, --traces, --force, --quiet and the cluster options.
void add_study_options(CLI::App* sub, McOptions& o, const StudyHelp& help);
/// The run options of the command line, reporting each row to bar.
experiment::StudyOptions study_options(const McOptions& o, Progress& bar);
/// The exit status of a run that started: kOk, or kFailure with a message on
/// stderr (printed with --quiet too) when it was interrupted (naming the
/// command that finishes it) or when every trial failed (status error).
int run_exit_code(const std::string& what, const experiment::RunTally& r, const experiment::ResultFolder& folder);

/// Splits "V1,V2,..." at the commas outside brackets, braces and quotes.
std::vector<std::string> split_values(const std::string& text);

}  // namespace ibvs::app
