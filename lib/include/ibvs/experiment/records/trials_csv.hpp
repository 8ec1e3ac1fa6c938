#pragma once
// trials.csv: the spec's columns, then the extras (see README, Monte Carlo),
// all from the field list of experiment/trial_row.hpp. One function formats
// one row and one reads it back, so that mc, sweep, and merging or resuming
// runs write byte-identical rows.
#include <string>
#include <vector>

#include "ibvs/experiment/records/trial_row.hpp"
#include "ibvs/io/csv.hpp"

namespace ibvs::experiment {

/// Column names; with_cell adds the sweep-only columns ("cell").
std::vector<std::string> trials_columns(bool with_cell = false);
/// The header line, '\n' included.
std::string trials_header(bool with_cell = false);
/// One row into `row` (cleared first; end() not called). Empty fields where a
/// trial produced no value (no row, or not converged for time_to_converge).
void format_trial_row(const experiment::TrialRow& r, io::CsvRow& row, bool with_cell = false);
/// The fields of one record (as many as trials_columns(with_cell)) into r;
/// false when the count is wrong or a field does not parse.
bool parse_trial_row(const std::vector<std::string>& fields, bool with_cell, experiment::TrialRow& r);

}  // namespace ibvs::experiment
