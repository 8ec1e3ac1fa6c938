#pragma once
// Where a command writes when --out is not given: results/<config>/<command>,
// with what the command line changed appended, so that a run, an mc, a sweep
// and each --set variant of one config never share a folder, and a replayed
// trial lands beside the study it belongs to (docs/results.md, "Default
// folders").
#include <filesystem>
#include <string>
#include <vector>

namespace ibvs::app {

/// results/<stem of config>/<command>[+<change>...]; each change ("control.gain=0.8",
/// "trials=50", "shard=0-4") is kept readable (characters outside
/// [A-Za-z0-9._=,-] become '_'); past 80 characters they are replaced by a
/// digest of them ("mc+set-3f9a0c21d4e6").
std::filesystem::path default_folder(const std::string& config, const std::string& command,
                                     const std::vector<std::string>& changes);

/// The folder of trial K of a study inside the study's folder: DIR/trial_0000K
/// (a sweep: DIR/cell_CCC_trial_0000K).
std::filesystem::path replay_folder(const std::filesystem::path& study, long long trial, long long cell);

}  // namespace ibvs::app
