#pragma once
// The MPI backend of mc and sweep (built when IBVS_WITH_MPI; see README,
// "Beyond one machine"). Rank 0 coordinates: it hands chunks of the job list
// to every rank (itself included, on a second thread), receives their rows,
// puts them back in order and writes every file. The other ranks only run
// trials. Chunks are sized per rank from its measured rate (about 0.25 s of
// work each, smaller towards the end) and each rank has two in flight, so a
// rank never waits for the coordinator and slow trials do not leave ranks idle.
#include <memory>
#include <string>
#include <vector>

#include "ibvs/scenario/config.hpp"
#include "ibvs/experiment/engines/engine.hpp"

namespace ibvs::app::mpi {

/// True when a launcher (mpirun, srun) started this process as one of several ranks.
bool launched_with_ranks();
/// True when this binary was built with MPI.
bool available();

/// MPI_Init on construction, MPI_Finalize on destruction. One per process
/// (instance()), so that `ibvs batch` under mpirun runs one mc or sweep after
/// another on the same ranks; each run is bracketed by begin() and end().
class Session {
 public:
  /// The process's session, made on first use; finalized when the process exits.
  static Session& instance();
  Session();
  ~Session();
  /// A run starts: the other ranks will say hello to rank 0's coordinator.
  void begin();
  /// A run ends: on rank 0, stops the other ranks' serve() if the coordinator
  /// did not (rank 0 refused the run, or had nothing to run).
  void end();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }

  /// Rank 0: the engine that spreads jobs over all ranks. config_hash is
  /// compared with every rank's, so that ranks that read other files refuse.
  experiment::Engine coordinator(std::string config_hash);
  /// Ranks > 0: run the chunks rank 0 sends until it says stop. eo holds the
  /// threads, the hard stop and the trace names. Returns the exit status.
  int serve(const std::vector<const Config*>& cells, const experiment::EngineOptions& eo, const std::string& config_hash);

  struct State;

 private:
  int serve_loop(const std::vector<const Config*>& cells, const experiment::EngineOptions& eo,
                 const std::string& config_hash);
  int rank_ = 0, size_ = 1;
  std::shared_ptr<State> state_;
};

}  // namespace ibvs::app::mpi
