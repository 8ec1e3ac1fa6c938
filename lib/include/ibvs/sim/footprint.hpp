#pragma once
// What a run will cost before it starts: the memory its workspaces take and the
// bytes its traces can reach, so that a run that cannot fit is refused with the
// numbers instead of dying of std::bad_alloc or filling the disk
// (docs/config-limits.md).
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "ibvs/scenario/config.hpp"

namespace ibvs {

/// The command-line flag that lifts the limits below.
inline constexpr std::string_view kAllowLargeFlag = "--allow-large";
/// Default bound on the trace bytes one command may write (2 GiB).
inline constexpr std::uint64_t kMaxTraceBytes = std::uint64_t(2) << 30;

/// The cost of one config (one cell of a study).
struct Footprint {
  std::uint64_t workspace_bytes = 0;  // one Workspace with its estimator: one per thread
  std::uint64_t estimator_bytes = 0;  // of which the estimator's own buffers
  std::uint64_t trace_rows = 0;       // rows of a trace at most: iterations 0..max_iterations
  std::uint64_t trace_row_bytes = 0;  // bytes of a trace row at most
  std::uint64_t trace_bytes() const { return trace_rows * trace_row_bytes; }
};

/// Upper estimates from the config alone (nothing is allocated): buffers per
/// point, the estimator's own (EstimatorInfo::state_bytes), and 25 bytes per
/// trace field (the longest shortest-round-trip double and its comma).
Footprint footprint(const Config& c);

/// What a command is about to do with its configs.
struct RunPlan {
  int threads = 1;              // requested; 0: OpenMP's default. Capped by the trial count
  bool traces = false;          // one trace per trial (`ibvs run`: its trace.csv)
  bool keep_trial_stats = true;  // summaries keep two doubles per trial (mc, sweep)
};

/// The totals of a plan, and what they are made of, for the message.
struct Estimate {
  std::uint64_t memory_bytes = 0;
  std::uint64_t trace_bytes = 0;
  int threads = 1;
  std::uint64_t trials = 0;
  std::string memory_detail, trace_detail;  // "2 threads x 640 MiB (gpf: ...)"
};
Estimate estimate(std::span<const Config* const> cells, const RunPlan& plan);

struct Limits {
  std::uint64_t memory_bytes;             // default: the machine's physical memory (and RLIMIT_AS, RLIMIT_DATA)
  std::uint64_t trace_bytes = kMaxTraceBytes;
};
Limits default_limits();

/// Throws ConfigError (file as given) naming each limit exceeded, what is
/// needed, and kAllowLargeFlag, unless allow_large.
void check_limits(const Estimate& e, const Limits& limits, const std::string& file, bool allow_large);

/// estimate + check_limits against default_limits(): one call for a command.
void check_footprint(std::span<const Config* const> cells, const RunPlan& plan, const std::string& file,
                     bool allow_large);
void check_footprint(const Config& c, const RunPlan& plan, const std::string& file, bool allow_large);

/// "1.5 GiB", "640 MiB", "12 KiB", "100 B".
std::string format_bytes(std::uint64_t bytes);

}  // namespace ibvs
