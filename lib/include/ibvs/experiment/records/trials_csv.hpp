#pragma once
// trials.csv: the spec's columns, then the extras (see README, Monte Carlo),
// all from the field list of experiment/trial_row.hpp. One function formats
// one row and one reads it back, so that mc, sweep, and merging or resuming
// runs write byte-identical rows.
#include <span>
#include <string>
#include <vector>

#include "ibvs/experiment/records/trial_row.hpp"
#include "ibvs/io/csv.hpp"

namespace ibvs {
struct Config;
}

namespace ibvs::experiment {

/// Column names; a sweep adds "cell", occlusion its counters (Columns; a bool is the cell flag).
std::vector<std::string> trials_columns(Columns c = {});
/// The header line, '\n' included.
std::string trials_header(Columns c = {});
/// One row into `row` (cleared first; end() not called). Empty fields where a
/// trial produced no value (no row, or not converged for time_to_converge).
void format_trial_row(const experiment::TrialRow& r, io::CsvRow& row, Columns c = {});
/// The fields of one record (as many as trials_columns(c)) into r;
/// false when the count is wrong or a field does not parse.
bool parse_trial_row(const std::vector<std::string>& fields, Columns c, experiment::TrialRow& r);
/// Whether some cell's config hides points (/occlusion): its trials.csv has the counters.
bool any_occlusion(std::span<const Config* const> cells);

}  // namespace ibvs::experiment
