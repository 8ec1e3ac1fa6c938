#pragma once
// What the subcommands share: error reporting with the spec's exit codes and
// Ctrl-C handling.
#include <atomic>
#include <filesystem>
#include <functional>
#include <string>

namespace ibvs::app {

enum Exit : int { kOk = 0, kFailure = 1, kBadInput = 2 };

/// Runs f, turning config problems and refused output folders (nothing was
/// run) into a message and exit 2, and a failed write after the run started
/// (io::WriteError) or any other exception into a message and exit 1.
int guarded(const std::function<int()>& f);

/// Set by the first SIGINT, SIGTERM, SIGHUP or SIGQUIT; the second sets hard_stop().
std::atomic<bool>& stop_requested();
std::atomic<bool>& hard_stop();
void install_signal_handlers();

/// results/<config file stem> unless --out was given.
std::filesystem::path default_out_dir(const std::string& config_path, const std::string& out);

}  // namespace ibvs::app
