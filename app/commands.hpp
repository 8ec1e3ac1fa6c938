#pragma once
// One file per subcommand: setup_X declares its options on the app and
// returns the exit status through `exit_code` when it runs.
#include <CLI/CLI.hpp>
#include <string>

#include "ibvs/config/keys.hpp"

namespace ibvs::app {

/// command_line: the whole command as typed (shell words), recorded in run.json and summary.json.
void setup_run(CLI::App& app, int& exit_code, const std::string& command_line);
void setup_validate(CLI::App& app, int& exit_code);
void setup_estimators(CLI::App& app, int& exit_code);
void setup_keys(CLI::App& app, int& exit_code);
void setup_init(CLI::App& app, int& exit_code);

/// A key table as `ibvs keys` prints it: aligned columns, or tab-separated
/// (path, type, default, range, meaning) when tsv. prefix: "estimator." etc.
std::string format_key_table(config::KeyTable keys, const std::string& prefix, bool tsv);
void setup_mc(CLI::App& app, int& exit_code, const std::string& command_line);
void setup_sweep(CLI::App& app, int& exit_code, const std::string& command_line);
void setup_batch(CLI::App& app, int& exit_code, const std::string& command_line);
void setup_merge(CLI::App& app, int& exit_code, const std::string& command_line);  // cmd_merge.cpp: joins --shard folders
void setup_show(CLI::App& app, int& exit_code);  // cmd_show.cpp: prints the summary of a result folder
void setup_plot(CLI::App& app, int& exit_code);   // cmd_plot.cpp: runs share/plot/ibvs_plot.py
void setup_man(CLI::App& app, int& exit_code);    // cmd_man.cpp: ibvs(1), hidden

}  // namespace ibvs::app
