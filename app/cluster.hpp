#pragma once
// What mc and sweep do beyond one process: --shard K/N (a job of a job
// array), --resume DIR (finish an interrupted run, in DIR or with --out
// elsewhere) and MPI ranks under mpirun. cmd_mc and cmd_sweep read the
// manifest of --resume first (resume_manifest, starting_config), build one
// Cluster after loading the config, and ask it, in this order: serve() (an MPI
// rank other than 0 stops there), run_shard() (a shard run stops there),
// prepare(so) before run_monte_carlo/run_sweep, finish() after it.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ibvs/scenario/config.hpp"
#include "ibvs/experiment/records/result_folder.hpp"
#include "ibvs/experiment/engines/resume.hpp"
#include "ibvs/experiment/records/manifest.hpp"
#include "ibvs/experiment/engines/study.hpp"
#include "ibvs/experiment/engines/mpi.hpp"
#include "study_commands.hpp"

namespace ibvs::app {

namespace mpi = experiment::mpi;

/// Adds --shard K/N and --resume DIR to mc or sweep.
void add_cluster_options(CLI::App* sub, McOptions& o);
/// The footer lines that explain them.
std::string cluster_help();

/// With --resume DIR: DIR's manifest, checked (its resolved config hashes to
/// its config_hash; trials.csv matches the digest it records; the kind is
/// this command's). Nothing without --resume. Throws io::OutputError.
std::optional<experiment::Manifest> resume_manifest(const McOptions& o, bool sweep);
/// The config JSON the command starts from before --set, --trials and --vary:
/// CONFIG's, or with --resume DIR alone the manifest's resolved config. Sets
/// `file` to the config's name. Throws io::OutputError when there is neither.
nlohmann::json starting_config(const McOptions& o, const std::optional<experiment::Manifest>& m, std::string& file);

class Cluster {
 public:
  /// base: the config (a sweep's base); cells: what runs (mc: {&base}); m:
  /// resume_manifest(). Takes the output folder (locked, claimed) on rank 0.
  /// Throws io::OutputError when the folder is refused or --resume DIR does
  /// not fit this config (naming the first differing key).
  Cluster(const McOptions& o, const Config& base, std::vector<const Config*> cells, bool sweep,
          std::optional<experiment::Manifest> m);
  ~Cluster();

  /// On an MPI rank other than 0: runs rank 0's chunks, returns the exit status.
  std::optional<int> serve();
  /// With --shard (or --resume of a shard folder): runs the shard into its folder, returns the exit status.
  std::optional<int> run_shard();
  /// Otherwise, before the run: the folder, the engine (MPI, resume), the manifest.
  void prepare(experiment::StudyOptions& so);
  /// After the run: removes the row files a killed run left (a resume in place).
  void finish();
  const experiment::ResultFolder& folder() const { return *folder_; }

 private:
  experiment::Engine inner_engine();
  void check_resume(const McOptions& o);
  const McOptions& o_;
  const Config& base_;
  std::vector<const Config*> cells_;
  bool sweep_;
  std::string hash_;
  std::filesystem::path out_;
  experiment::Shard shard_;
  std::optional<experiment::Manifest> resumed_;  // the manifest of --resume DIR
  bool in_place_ = false;                        // --resume DIR without another --out
  bool traces_ = false;                          // --traces, or a resumed run that wrote traces
  mpi::Session* mpi_ = nullptr;                  // under mpirun
  std::unique_ptr<experiment::ResultFolder> source_, folder_;  // --resume DIR read elsewhere; the folder written
  std::unique_ptr<experiment::Plan> plan_;
  std::unique_ptr<experiment::ExistingRows> rows_;
};

}  // namespace ibvs::app
