#pragma once
// The terminal of `ibvs run --watch`: non-canonical, no-echo input (signals
// stay on, so Ctrl-C still reaches the SIGINT handler) and a hidden cursor,
// restored on every exit path: the destructor, a fatal signal, Ctrl-Z (and
// taken back on fg).
#include <array>
#include <csignal>
#include <string>
#include <utility>

namespace ibvs::app::watch {

// Not SIGHUP and SIGQUIT: like SIGINT they stop the trial (common.cpp), and the trace is committed.
inline constexpr std::array kFatal = {SIGSEGV, SIGABRT, SIGBUS, SIGFPE, SIGILL};

class RawTerminal {
 public:
  explicit RawTerminal(bool color);
  ~RawTerminal();
  RawTerminal(const RawTerminal&) = delete;
  RawTerminal& operator=(const RawTerminal&) = delete;

  /// Keys typed so far, waiting up to timeout_ms for the first one.
  std::string read_keys(int timeout_ms);
  /// Columns and rows; COLUMNS/LINES or 80x24 when the terminal does not say.
  static std::pair<int, int> size();

 private:
  bool keys_ = false;
  std::array<void (*)(int), kFatal.size()> old_fatal_{};
  void (*old_tstp_)(int) = SIG_DFL;
};

/// Whether the terminal came back from Ctrl-Z since the last take_redraw():
/// the screen is to be cleared and redrawn whole.
bool redraw_pending();
bool take_redraw();
/// Whether the locale's character set is UTF-8 (box drawing) or not (ASCII).
bool utf8_locale();

}  // namespace ibvs::app::watch
