#pragma once
// summary.json (one per mc or sweep run) and sweep.csv (one row per cell).
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ibvs/config/params.hpp"
#include "ibvs/experiment/records/stats.hpp"
#include "ibvs/io/csv.hpp"

namespace ibvs::experiment {

/// The statistics of one cell as JSON: counts, success rate and its 95 %
/// Wilson interval, median and p90 of iterations (converged trials) and of the
/// final mean depth error; NaN becomes null.
nlohmann::json cell_summary_json(const experiment::CellStats& s, std::uint64_t requested);

/// sweep.csv columns: cell, one per axis (named by its key), estimator, then the statistics.
std::vector<std::string> sweep_columns(const std::vector<experiment::SweepAxis>& axes);
std::string sweep_header(const std::vector<experiment::SweepAxis>& axes);
/// One row (not ended). A string value is written as itself, any other JSON as its text.
void format_sweep_row(std::size_t cell, const std::vector<nlohmann::json>& values, const std::string& estimator,
                      const experiment::CellStats& s, std::uint64_t requested, io::CsvRow& row);

/// FNV-1a 64 of the canonical dump of a resolved config (sorted keys, compact),
/// as "fnv1a64:<16 hex digits>": outputs of the same resolved config carry the same hash.
std::string config_hash(const nlohmann::json& resolved);

}  // namespace ibvs::experiment
