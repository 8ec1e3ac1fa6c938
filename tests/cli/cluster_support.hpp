#pragma once
// Shared by test_shard, test_resume and test_mpi: running shell commands
// and comparing output folders.
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "support/small_mc.hpp"

namespace ibvs::test::cluster {

/// Runs a shell command line (stderr merged, stdin closed).
inline RunResult run_shell_closed(const std::string& cmd) { return run_shell(cmd + " </dev/null"); }

/// summary.json without what differs between any two runs: how long they took, on how many threads,
/// and the command that made them (a resume or a merge is another command line; its version is
/// recorded too, as any two builds may differ there).
inline nlohmann::json summary_without_timing(const std::filesystem::path& dir) {
  nlohmann::json j = nlohmann::json::parse(read_file(dir / "summary.json"));
  for (const char* k : {"wall_time_s", "trials_per_second", "threads", "command_line", "ibvs_version"}) j.erase(k);
  return j;
}

/// The result files of two folders are the same: trials.csv (and sweep.csv) byte for byte, summary.json up to timing.
inline void require_same_results(const std::filesystem::path& a, const std::filesystem::path& b, bool sweep) {
  const std::string ta = read_file(a / "trials.csv");
  REQUIRE(ta.size() > 100);
  CHECK(ta == read_file(b / "trials.csv"));
  if (sweep) CHECK(read_file(a / "sweep.csv") == read_file(b / "sweep.csv"));
  CHECK(summary_without_timing(a) == summary_without_timing(b));
}

}  // namespace ibvs::test::cluster
