#pragma once
// The manifest that every output folder of mc and sweep carries, so that
// shards can be merged and interrupted runs resumed against the config that
// produced them, and the digest of the rows it vouches for.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ibvs/experiment/planning/shard.hpp"
#include "ibvs/scenario/config.hpp"

namespace ibvs::experiment {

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
  std::string config_hash;  // experiment::config_hash of the resolved config, as in summary.json
  nlohmann::json resolved;  // the resolved config itself, so that merge needs no config file
  std::vector<std::uint64_t> trials_per_cell;
  Shard shard;
  bool traces = false;  // the run writes traces/ (a resume writes the traces of the trials it runs)
  std::optional<RowsRecord> rows;
};

inline constexpr const char* kManifestName = "manifest.json";

/// The manifest of a run of base (the sweep's base config for a sweep) over cells.
Manifest make_manifest(const Config& base, const std::vector<const Config*>& cells, bool sweep, Shard shard);
nlohmann::json to_json(const Manifest& m);
/// Writes DIR/manifest.json (atomically, replacing an older one).
void write_manifest(const std::filesystem::path& dir, const Manifest& m);
/// Reads DIR/manifest.json; throws io::OutputError saying what is wrong with it:
/// a field that does not match what the plan gives (jobs_total, trials, ...),
/// a resolved_config that does not hash to its config_hash, or a manifest
/// whose manifest_sha256 (of the rest of it) does not match (edited).
Manifest read_manifest(const std::filesystem::path& dir);
/// SHA-256 of a file's bytes (hex); throws io::OutputError when it cannot be read.
std::string file_sha256(const std::filesystem::path& file);
/// Checks DIR/trials.csv against the digest and the row count DIR's manifest
/// records (when it records one; require: it must); throws io::OutputError
/// naming the file and both digests when they differ (a row was edited, added
/// or removed).
void verify_rows(const std::filesystem::path& dir, const Manifest& m, bool require);
/// The first key (JSON pointer, in key order) where a and b differ, with both
/// values: "/control/gain: 1.5 in theirs, 1.2 in ours"; nothing when equal.
std::optional<std::string> first_difference(const nlohmann::json& theirs, const nlohmann::json& ours,
                                            const std::string& their_name, const std::string& our_name);

/// The config hash DIR's results were made with: its manifest's, else its
/// summary.json's (a run from before manifests); nothing when DIR has neither.
std::optional<std::string> folder_config_hash(const std::filesystem::path& dir);

}  // namespace ibvs::experiment
