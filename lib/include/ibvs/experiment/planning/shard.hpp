#pragma once
// Splitting a run into shards for job arrays (the manifest that records which
// shard a folder holds is records/manifest.hpp).
//
// The partition: the run's jobs in output order (cell-major, position
// p = offset(cell) + trial, offset(cell) = trials of the cells before it) are
// dealt round-robin: shard K of N holds the positions p with p mod N == K.
// Round-robin rather than blocks so that each shard gets the same share of
// every cell of a sweep (cells differ in cost by orders of magnitude).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ibvs/scenario/config.hpp"
#include "ibvs/experiment/planning/jobs.hpp"

namespace ibvs::experiment {

struct Shard {
  std::uint64_t index = 0, count = 1;  // K of N; 0/1 is the whole run
  bool whole() const { return count == 1; }
};

/// "K/N" with 0 <= K < N; throws config::ConfigError naming --shard otherwise.
Shard parse_shard(const std::string& text);
/// "K/N"
std::string to_string(const Shard& s);

/// The partition rule in words, as the manifest records it.
inline constexpr const char* kPartitionRule =
    "position p = offset(cell) + trial in output order; shard K of N holds p mod N == K";

/// The jobs of one shard of a run over cells with the given trial counts.
/// Local position i (0, 1, ... in output order) is global position i*N + K.
class Plan {
 public:
  Plan(std::vector<std::uint64_t> trials_per_cell, Shard shard = {});
  std::uint64_t total() const { return offsets_.back(); }  // jobs of the whole run
  std::uint64_t size() const;                              // jobs of this shard
  const Shard& shard() const { return shard_; }
  std::size_t cells() const { return trials_.size(); }
  std::uint64_t trials(std::size_t cell) const { return trials_[cell]; }
  Job job(std::uint64_t local) const;
  /// Local position of (cell, trial), or nothing when it is not a job of this shard.
  std::optional<std::uint64_t> local_of(std::uint32_t cell, std::uint64_t trial) const;
  /// The jobs at the local positions [first, last) as a JobList (consecutive trials joined).
  JobList jobs(std::uint64_t first, std::uint64_t last) const;
  JobList jobs() const { return jobs(0, size()); }
  /// Appends the jobs at the local positions [first, last) to list.
  void append_jobs(JobList& list, std::uint64_t first, std::uint64_t last) const;
  /// Per cell: {"cell", "first", "step", "count"}: the trials first, first+step, ... of this shard.
  nlohmann::json trial_ranges() const;

 private:
  std::vector<std::uint64_t> trials_, offsets_;  // offsets_[c]: global position of (c, 0); back(): total
  Shard shard_;
};

}  // namespace ibvs::experiment
