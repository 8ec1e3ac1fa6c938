#include "watch_terminal.hpp"

#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace ibvs::app::watch {

namespace {

// Async-signal-safe state for the fatal-signal and job-control handlers.
termios g_saved{};
termios g_raw{};
volatile std::sig_atomic_t g_raw_active = 0;
volatile std::sig_atomic_t g_redraw = 0;
volatile std::sig_atomic_t g_color = 0;  // SGR reset on exit only when colours were used

constexpr char kShowCursor[] = "\x1b[?25h";
constexpr char kResetStyle[] = "\x1b[0m";
constexpr char kHideCursor[] = "\x1b[?25l";

void restore_now() {
  if (g_raw_active) ::tcsetattr(STDIN_FILENO, TCSANOW, &g_saved);
  ssize_t ignored = ::write(STDOUT_FILENO, kShowCursor, sizeof kShowCursor - 1);
  if (g_color) ignored = ::write(STDOUT_FILENO, kResetStyle, sizeof kResetStyle - 1);
  (void)ignored;
}

extern "C" void on_fatal(int sig) {
  restore_now();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

extern "C" void on_tstp(int) {
  // Ctrl-Z: give the shell a sane terminal, stop, and take raw mode back on fg.
  restore_now();
  std::signal(SIGTSTP, SIG_DFL);
  sigset_t s;
  sigemptyset(&s);
  sigaddset(&s, SIGTSTP);
  sigprocmask(SIG_UNBLOCK, &s, nullptr);
  std::raise(SIGTSTP);
  std::signal(SIGTSTP, on_tstp);
  if (g_raw_active) ::tcsetattr(STDIN_FILENO, TCSANOW, &g_raw);
  ssize_t ignored = ::write(STDOUT_FILENO, kHideCursor, sizeof kHideCursor - 1);
  (void)ignored;
  g_redraw = 1;
}

}  // namespace

RawTerminal::RawTerminal(bool color) {
  g_color = color;
  keys_ = ::isatty(STDIN_FILENO) == 1 && ::tcgetattr(STDIN_FILENO, &g_saved) == 0;
  for (std::size_t i = 0; i < kFatal.size(); ++i) old_fatal_[i] = std::signal(kFatal[i], on_fatal);
  old_tstp_ = std::signal(SIGTSTP, on_tstp);
  if (keys_) {
    g_raw = g_saved;
    g_raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
    g_raw.c_cc[VMIN] = 0;
    g_raw.c_cc[VTIME] = 0;
    g_raw_active = ::tcsetattr(STDIN_FILENO, TCSANOW, &g_raw) == 0;
    keys_ = g_raw_active;
  }
  std::fputs("\x1b[?25l\x1b[2J\x1b[H", stdout);
  std::fflush(stdout);
}

RawTerminal::~RawTerminal() {
  std::fflush(stdout);
  restore_now();
  g_raw_active = 0;
  std::signal(SIGTSTP, old_tstp_);
  for (std::size_t i = 0; i < kFatal.size(); ++i) std::signal(kFatal[i], old_fatal_[i]);
}

std::string RawTerminal::read_keys(int timeout_ms) {
  std::string got;
  if (!keys_) {
    if (timeout_ms > 0) ::poll(nullptr, 0, timeout_ms);
    return got;
  }
  pollfd p{STDIN_FILENO, POLLIN, 0};
  if (::poll(&p, 1, timeout_ms) <= 0) return got;
  char buf[64];
  const ssize_t n = ::read(STDIN_FILENO, buf, sizeof buf);
  if (n > 0) got.assign(buf, static_cast<std::size_t>(n));
  else if (n == 0) keys_ = false;  // stdin closed: keep running without keys
  return got;
}

std::pair<int, int> RawTerminal::size() {
  winsize ws{};
  if (::ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0 && ws.ws_row > 0) return {ws.ws_col, ws.ws_row};
  auto env = [](const char* name, int fallback) {
    const char* s = std::getenv(name);
    const int v = s ? std::atoi(s) : 0;
    return v > 0 ? v : fallback;
  };
  return {env("COLUMNS", 80), env("LINES", 24)};
}

bool redraw_pending() { return g_redraw != 0; }

bool take_redraw() {
  if (!g_redraw) return false;
  g_redraw = 0;
  return true;
}

bool utf8_locale() {
  for (const char* v : {"LC_ALL", "LC_CTYPE", "LANG"}) {
    const char* s = std::getenv(v);
    if (!s || !*s) continue;
    std::string l(s);
    std::transform(l.begin(), l.end(), l.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return l.find("utf-8") != std::string::npos || l.find("utf8") != std::string::npos;
  }
  return false;
}

}  // namespace ibvs::app::watch
