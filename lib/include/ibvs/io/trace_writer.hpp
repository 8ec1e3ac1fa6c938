#pragma once
// trace.csv: the spec's columns, true_error_norm_px, excitation, null_velocity_norm,
// the estimator's extra per-point columns, the feature family's rows (none for
// the spec's Cartesian points, whose features are the u_i, v_i columns), then cond_L.
#include <string>
#include <vector>

#include "ibvs/io/atomic_file.hpp"
#include "ibvs/io/csv.hpp"
#include "ibvs/sim/trial.hpp"

namespace ibvs::io {

/// Header names for a trace of this config, estimator and feature family; seen_i
/// columns when `seen` (a workspace with /occlusion: !ws.seen.empty()).
std::vector<std::string> trace_columns(Eigen::Index n_points, const DepthEstimator& est,
                                       const FeatureSet& features = *cartesian_points(), bool seen = false);
/// Formats one row (without allocating once the buffer has grown).
void format_trace_row(const Trial& t, CsvRow& row);

/// A TraceSink into an AtomicFile: header first, then one row per iteration.
class TraceCsvWriter final : public TraceSink {
 public:
  TraceCsvWriter(AtomicFile& out, const Workspace& ws);
  void row(const Trial& t) override;

 private:
  AtomicFile& out_;
  CsvRow row_;
};

}  // namespace ibvs::io
