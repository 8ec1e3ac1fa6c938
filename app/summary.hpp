#pragma once
// The readable summary printed after a run: status, iterations, final error,
// depth errors, time and files; coloured on a terminal. The building blocks
// (color_enabled, Tone, SummaryText) are for every subcommand's summary.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "ibvs/experiment/engines/study.hpp"
#include "ibvs/sim/trial.hpp"

namespace ibvs::app {

/// Colour on `stream` unless --no-color was given, NO_COLOR is set to a
/// non-empty value (https://no-color.org), TERM is "dumb", or it is not a terminal.
bool color_enabled(std::FILE* stream, bool no_color_flag);

/// What a piece of text means; the colour follows from it.
enum class Tone { plain, good, warn, bad, label, dim, path };
/// converged: good; max_iterations, interrupted: warn; feature_lost, diverged, error: bad.
Tone tone_of(std::string_view status);
inline Tone tone_of(Status s) { return tone_of(to_string(s)); }

/// Builds a summary: a headline, then aligned "label  value" lines.
class SummaryText {
 public:
  explicit SummaryText(bool color, std::size_t label_width = 13) : color_(color), width_(label_width) {}
  /// "subject: STATUS detail"
  SummaryText& headline(std::string_view subject, std::string_view status, std::string_view detail);
  SummaryText& field(std::string_view label, std::string_view value);
  /// The text in its tone's colour (unchanged when colour is off).
  std::string paint(std::string_view text, Tone tone) const;
  const std::string& str() const { return text_; }
  /// On stdout a failure throws StdoutError (exit 1); on stderr it is ignored.
  void print(std::FILE* out) const;

 private:
  bool color_;
  std::size_t width_;
  std::string text_;
};

/// A sink that forwards every row and keeps the per-point depths of the last one.
class LastRowSink final : public TraceSink {
 public:
  explicit LastRowSink(TraceSink* next = nullptr) : next_(next) {}
  void row(const Trial& t) override;
  const VecX& z() const { return z_; }
  const VecX& zhat() const { return zhat_; }
  const VecX& zstd() const { return zstd_; }
  /// The estimator's clamped estimates up to the last row (DepthEstimator::clamped_estimates).
  long long clamped() const { return clamped_; }
  long long estimates() const { return estimates_; }

 private:
  TraceSink* next_;
  VecX z_, zhat_, zstd_;
  long long clamped_ = 0, estimates_ = 0;
};

/// Everything the run summary shows.
struct RunSummary {
  std::string name, estimator;
  std::string features = "points";  // the feature family
  TrialResult result;
  double dt = 0;
  double wall_seconds = 0;
  std::vector<double> depth_error_pct;  // per point at the last row: 100 |zhat - z| / z
  std::vector<double> z, zhat;          // per point at the last row
  long long clamped = 0, estimates = 0;  // estimates at the estimator's depth clamp, of all (point x row)
  bool occluded = false;                 // /occlusion was on: the summary reports its counters
  std::vector<std::pair<std::string, std::filesystem::path>> files;  // ("trace", path), ...
};

RunSummary make_run_summary(const Config& cfg, const TrialResult& r, const LastRowSink& last, double wall_seconds);
/// The summary as `ibvs run` prints it. Up to kAllPoints points, each one's
/// final depth error; beyond, the first and the worst kShownPoints and the count.
std::string format_run_summary(const RunSummary& s, bool color);
inline constexpr std::size_t kAllPoints = 16, kShownPoints = 8;
/// "i: e %" for the points `which` of the per-point depth errors `pct`, eight to a line.
std::string format_points(const std::vector<double>& pct, const std::vector<std::size_t>& which);

/// What run.json records beyond the summary: where the run came from.
struct RunOrigin {
  long long trial = -1;  // --trial K, or -1
  std::string ibvs_version, command_line, start_time;  // start_time: UTC ISO 8601
};
/// DIR/run.json of a run (docs/file-formats.md): the summary, the resolved
/// config, the seed and the origin; files are named relative to dir.
nlohmann::json run_record(const Config& cfg, const RunSummary& s, const RunOrigin& origin, const std::filesystem::path& dir);
/// The summary back from run.json, with its files under dir (what `ibvs show DIR` prints).
/// Throws std::runtime_error naming the key that is missing or of the wrong type.
RunSummary run_summary_from_record(const nlohmann::json& j, const std::filesystem::path& dir);
/// Now in UTC, ISO 8601: "2026-12-18T23:14:05Z".
std::string utc_now_iso8601();

/// Trials with a verdict, over every cell: rows of status interrupted are not counted.
std::uint64_t decided_trials(const experiment::RunTally& r);
/// "20 of 20 trials", or for a run that was stopped "interrupted: 3 of 20 trials finished".
std::string trials_done_text(const experiment::RunTally& r);
/// The table `ibvs mc` prints at the end (study_summary.cpp).
std::string format_mc_summary(const std::string& name, const std::string& estimator, const experiment::StudyResult& r);
/// What the sweep table shows of a cell besides its statistics.
struct SweepCellLabel {
  std::vector<nlohmann::json> values;  // one per axis
  std::string estimator;
};
/// The table `ibvs sweep` prints at the end; axes: their keys.
std::string format_sweep_summary(const std::string& name, const std::vector<std::string>& axes,
                                 const std::vector<SweepCellLabel>& cells, const experiment::StudyResult& r);

}  // namespace ibvs::app
