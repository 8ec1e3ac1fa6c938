#pragma once
// `ibvs mc` and `ibvs sweep` as functions (so that `ibvs batch` runs them too),
// and the option set-up and run report the two share (study_options.cpp).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "ibvs/experiment/engines/study.hpp"

namespace CLI {
class App;
class Option;
}

namespace ibvs::app {

/// --out FOLDER: an empty name is refused (it would silently mean the default folder).
void check_out_folder(CLI::Option* out);

class Progress;

/// `ibvs run` (cmd_run.cpp).
struct RunOptions {
  std::string config;
  std::string out;
  std::vector<std::string> sets;
  bool force = false;
  bool quiet = false;
  long long trial = -1;  // --trial K: trial K of the Monte Carlo study (experiment/draw.hpp)
  long long cell = -1;   // --cell C: of sweep cell C
  std::string study;     // --study DIR: the mc or sweep whose trial K is replayed (config from its manifest)
  bool watch = false;     // live terminal view (watch.hpp)
  double speed = 1;       // --watch playback, multiples of real time
  bool no_color = false;  // summary and view without colour
  bool allow_large = false;  // run past the trace and memory limits (sim/footprint.hpp)
  std::string command_line;  // as typed, for run.json
};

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
  std::vector<std::string> varies;  // sweep only: --vary KEY=V1,V2,...
  std::string command_line;  // as typed, for summary.json
};

struct SweepOptions : McOptions {};

/// The folder an mc (or a sweep: sweep true) writes without --out:
/// results/<config>/mc (or sweep) with its --set, --trials, --vary and --shard.
std::filesystem::path study_folder(const McOptions& o, bool sweep);

/// What batch shows of a run: a one-line result.
struct Brief {
  std::string kind;  // run, mc, sweep
  std::string text;
};

/// One trial into DIR/trace.csv and DIR/run.json.
int run_run(const RunOptions& o, Brief* brief = nullptr);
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

/// The folder name of each of batch's configs, independent of their order: the
/// file's stem; configs sharing a stem are told apart by their nearest parent
/// folders, as few as needed ("a/ekf.json", "b/ekf.json" -> "a-ekf", "b-ekf").
/// Throws config::ConfigError for a file given twice or names that still clash.
std::vector<std::string> member_names(const std::vector<std::string>& files);

/// Splits "V1,V2,..." at the commas outside brackets, braces and quotes.
std::vector<std::string> split_values(const std::string& text);

}  // namespace ibvs::app
