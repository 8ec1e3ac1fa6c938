#pragma once
// What the subcommands share: error reporting with the spec's exit codes,
// standard streams that cannot fail silently, and Ctrl-C handling.
#include <atomic>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include <fmt/format.h>

namespace ibvs::app {

enum Exit : int { kOk = 0, kFailure = 1, kBadInput = 2 };

/// Runs f, turning config problems and refused output folders (nothing was
/// run) into a message and exit 2, and a failed write after the run started
/// (io::WriteError) or any other exception into a message and exit 1. Then
/// flushes stdout: a product that did not reach it is exit 1 (check_stdout).
int guarded(const std::function<int()>& f);

/// Writes a message to stderr and ignores a failure (stderr closed, full, a
/// broken pipe): a message that cannot be shown must not abort the program
/// nor change its exit status.
void eprint_text(std::string_view text) noexcept;
template <class... T>
void eprint(fmt::format_string<T...> f, T&&... args) noexcept {
  try {
    eprint_text(fmt::format(f, std::forward<T>(args)...));
  } catch (...) {  // out of memory for a message: nothing more to say
  }
}

/// Standard output refused the product; guarded() reports it ("ibvs: cannot
/// write to standard output: <strerror>") and exits 1.
class StdoutError : public std::runtime_error {
 public:
  explicit StdoutError(int err);
  int error() const { return err_; }

 private:
  int err_;
};

/// Writes the product to stdout; throws StdoutError when the stream refuses it
/// (text still in stdio's buffer is checked by check_stdout at the end).
void oprint_text(std::string_view text);
template <class... T>
void oprint(fmt::format_string<T...> f, T&&... args) {
  oprint_text(fmt::format(f, std::forward<T>(args)...));
}

/// Flushes stdout. When it or an earlier write to it failed, says so on stderr
/// (once per process) and returns kFailure in place of kOk; any other code is
/// kept (the run already failed for a reason of its own).
int check_stdout(int code);
/// "ibvs: cannot write to standard output: <strerror(err)>", once per process.
void report_stdout_error(int err);

/// Makes the standard streams safe before anything runs: a closed descriptor
/// 0, 1 or 2 is opened on /dev/null (so that no file ibvs opens later becomes
/// "stdout" or "stderr"; writes to a closed stdout still fail), and stderr
/// becomes a stream whose writes never report failure, so that a message
/// written with fmt::print(stderr, ...) anywhere cannot throw.
void protect_standard_streams();

/// Set by the first SIGINT, SIGTERM, SIGHUP or SIGQUIT; the second sets hard_stop().
std::atomic<bool>& stop_requested();
std::atomic<bool>& hard_stop();
void install_signal_handlers();

/// results/<config file stem> unless --out was given.
std::filesystem::path default_out_dir(const std::string& config_path, const std::string& out);

}  // namespace ibvs::app
