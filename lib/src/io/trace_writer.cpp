#include "ibvs/io/trace_writer.hpp"

#include <fmt/format.h>

namespace ibvs::io {

std::vector<std::string> trace_columns(Eigen::Index n, const DepthEstimator& est, const FeatureSet& features,
                                       bool seen) {
  std::vector<std::string> c = {"iteration", "time", "error_norm", "error_norm_px", "vx", "vy", "vz", "wx",
                                "wy",        "wz",   "tx",         "ty",            "tz", "tux", "tuy", "tuz"};
  for (Eigen::Index i = 0; i < n; ++i)
    for (const char* f : {"u", "v", "z", "zhat", "zstd"}) c.push_back(fmt::format("{}_{}", f, i));
  c.emplace_back("true_error_norm_px");  // first after the spec's columns
  c.emplace_back("excitation");          // min_i |Omega_i(v)|^2, m^2/s^2
  c.emplace_back("null_velocity_norm");  // |z|, the active (null-space) part of v
  for (std::string_view x : est.extra_columns())
    for (Eigen::Index i = 0; i < n; ++i) c.push_back(fmt::format("{}_{}", x, i));
  if (!features.cartesian_points())
    for (Eigen::Index j = 0; j < features.rows(n); ++j) c.push_back(features.column(j));
  if (seen)  // /occlusion: 1 where the point is seen in the frame the controller uses
    for (Eigen::Index i = 0; i < n; ++i) c.push_back(fmt::format("seen_{}", i));
  c.emplace_back("cond_L");  // cond_2 of L_hat; last, so the estimator's columns keep their places
  return c;
}

void format_trace_row(const Trial& t, CsvRow& row) {
  const Workspace& w = t.workspace();
  row.clear();
  row << t.k() << t.time() << t.error_norm() << t.error_norm_px();
  for (int j = 0; j < 6; ++j) row << t.velocity()[j];
  const Vec3 tu = t.cMo().thetau();
  for (int j = 0; j < 3; ++j) row << t.cMo().translation()[j];
  for (int j = 0; j < 3; ++j) row << tu[j];
  for (Eigen::Index i = 0; i < w.n; ++i)
    row << w.uv[2 * i] << w.uv[2 * i + 1] << w.z[i] << w.zhat[i] << w.zstd[i];
  row << t.true_error_norm_px() << t.excitation() << t.null_velocity_norm();
  for (Eigen::Index j = 0; j < w.extras.rows(); ++j)
    for (Eigen::Index i = 0; i < w.n; ++i) row << w.extras(j, i);
  for (Eigen::Index j = 0; j < w.f.size(); ++j) row << w.f[j];
  for (const unsigned char s : w.seen) row << int{s};
  row << t.interaction_condition();
}

TraceCsvWriter::TraceCsvWriter(AtomicFile& out, const Workspace& ws) : out_(out) {
  for (const auto& name : trace_columns(ws.n, *ws.estimator, ws.features, !ws.seen.empty()))
    row_ << std::string_view(name);
  out_.write(row_.end());
}

void TraceCsvWriter::row(const Trial& t) {
  format_trace_row(t, row_);
  out_.write(row_.end());
}

}  // namespace ibvs::io
