#pragma once
// What runs a list of jobs: run_jobs (OpenMP threads of one process) or a
// replacement with the same contract (MPI ranks, resume, merge): on_row(i, row)
// called once per finished job, in list order, one call at a time.
#include <functional>
#include <span>

#include "ibvs/scenario/config.hpp"
#include "ibvs/experiment/engines/runner.hpp"

namespace ibvs::experiment {

using RowFn = std::function<void(std::size_t, const TrialRow&)>;
using Engine = std::function<EngineResult(std::span<const Config* const>, const JobList&, const EngineOptions&,
                                          const RowFn&)>;

}  // namespace ibvs::experiment
