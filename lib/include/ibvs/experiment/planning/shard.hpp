#pragma once
// Splitting a run into shards for job arrays, and the manifest that every
// output folder of mc and sweep carries so that shards can be merged and
// interrupted runs resumed against the config that produced them.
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
#include "ibvs/experiment/engines/runner.hpp"

namespace ibvs::experiment {

struct Shard {
  std::uint64_t index = 0, count = 1;  // K of N; 0/1 is the whole run
  bool whole() const { return count == 1; }
};

/// "K/N" with 0 <= K < N; throws config::ConfigError naming --shard otherwise.
Shard parse_shard(const std::string& text);
/// "K/N"
std::string to_string(const Shard& s);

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

/// What a run wrote into DIR/trials.csv, recorded when the file is committed.
struct RowsRecord {
  std::uint64_t count = 0;  // data rows
  std::string sha256;       // of the whole file, header included (io/sha256.hpp)
  bool complete = false;    // every job of the plan has its verdict (not interrupted)
};

/// DIR/manifest.json: what a folder of mc or sweep results is a run of.
/// Written when the run starts (without rows) and again when trials.csv is committed.
struct Manifest {
  std::string kind;         // "monte_carlo" or "sweep"
  std::string config_file;  // as given on the command line
  std::string config_hash;  // io::config_hash of the resolved config, as in summary.json
  nlohmann::json resolved;  // the resolved config itself, so that merge needs no config file
  std::vector<std::uint64_t> trials_per_cell;
  Shard shard;
  std::optional<RowsRecord> rows;
};

inline constexpr const char* kManifestName = "manifest.json";

/// The manifest of a run of base (the sweep's base config for a sweep) over cells.
Manifest make_manifest(const Config& base, const std::vector<const Config*>& cells, bool sweep, Shard shard);
nlohmann::json to_json(const Manifest& m);
/// Writes DIR/manifest.json (atomically, replacing an older one).
void write_manifest(const std::filesystem::path& dir, const Manifest& m);
/// Reads DIR/manifest.json; throws io::OutputError saying what is wrong with it,
/// including a resolved_config that does not hash to its config_hash (edited).
Manifest read_manifest(const std::filesystem::path& dir);
/// SHA-256 of a file's bytes (hex); throws io::OutputError when it cannot be read.
std::string file_sha256(const std::filesystem::path& file);
/// Checks DIR/trials.csv against the digest DIR's manifest records (when it
/// records one; require: it must); throws io::OutputError naming the file and
/// both digests when they differ (a row was edited, added or removed).
void verify_rows(const std::filesystem::path& dir, const Manifest& m, bool require);
/// The first key (JSON pointer, in key order) where a and b differ, with both
/// values: "/control/gain: 1.5 in theirs, 1.2 in ours"; nothing when equal.
std::optional<std::string> first_difference(const nlohmann::json& theirs, const nlohmann::json& ours,
                                            const std::string& their_name, const std::string& our_name);

/// The config hash DIR's results were made with: its manifest's, else its
/// summary.json's (a run from before manifests); nothing when DIR has neither.
std::optional<std::string> folder_config_hash(const std::filesystem::path& dir);

}  // namespace ibvs::experiment
