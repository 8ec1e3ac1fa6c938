// The live view of `ibvs run --watch`: ANSI escapes on a raw-mode terminal,
// redrawn in place at most 30 times a second, stepping the trial in between.
#include "watch.hpp"

#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "common.hpp"

namespace ibvs::app {

namespace {

using Clock = std::chrono::steady_clock;

// ---- terminal: raw mode restored on every exit path ------------------------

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

// Not SIGHUP and SIGQUIT: like SIGINT they stop the trial (common.cpp), and the trace is committed.
constexpr std::array kFatal = {SIGSEGV, SIGABRT, SIGBUS, SIGFPE, SIGILL};

/// Non-canonical, no-echo input (signals stay on, so Ctrl-C still reaches the
/// SIGINT handler), cursor hidden; the destructor undoes both.
class RawTerminal {
 public:
  explicit RawTerminal(bool color) {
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
  ~RawTerminal() {
    std::fflush(stdout);
    restore_now();
    g_raw_active = 0;
    std::signal(SIGTSTP, old_tstp_);
    for (std::size_t i = 0; i < kFatal.size(); ++i) std::signal(kFatal[i], old_fatal_[i]);
  }
  RawTerminal(const RawTerminal&) = delete;
  RawTerminal& operator=(const RawTerminal&) = delete;

  /// Keys typed so far, waiting up to timeout_ms for the first one.
  std::string read_keys(int timeout_ms) {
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

  /// Columns and rows; COLUMNS/LINES or 80x24 when the terminal does not say.
  static std::pair<int, int> size() {
    winsize ws{};
    if (::ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0 && ws.ws_row > 0) return {ws.ws_col, ws.ws_row};
    auto env = [](const char* name, int fallback) {
      const char* s = std::getenv(name);
      const int v = s ? std::atoi(s) : 0;
      return v > 0 ? v : fallback;
    };
    return {env("COLUMNS", 80), env("LINES", 24)};
  }

 private:
  bool keys_ = false;
  std::array<void (*)(int), kFatal.size()> old_fatal_{};
  void (*old_tstp_)(int) = SIG_DFL;
};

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

// ---- what the view remembers of the rows so far ----------------------------

/// Forwards each row to the trace and keeps what the view draws: the last
/// row, the error history and each point's track (halved when long, so memory stays bounded).
class History final : public TraceSink {
 public:
  static constexpr std::size_t kMax = 20000;

  History(TraceSink& next, Eigen::Index n) : next_(next), tracks_(static_cast<std::size_t>(n)) {}

  void row(const Trial& t) override {
    next_.row(t);
    const Workspace& w = t.workspace();
    k = t.k(), time = t.time(), e = t.error_norm(), e_px = t.error_norm_px();
    v = t.velocity();
    uv = w.uv, z = w.z, zhat = w.zhat, zstd = w.zstd;
    e_max = std::max(e_max, e);
    v_max = std::max(v_max, v.head<3>().cwiseAbs().maxCoeff());
    w_max = std::max(w_max, v.tail<3>().cwiseAbs().maxCoeff());
    ++rows;
    if (seen_++ % stride_ != 0) return;
    err.push_back(e);
    for (std::size_t i = 0; i < tracks_.size(); ++i) tracks_[i].push_back(uv.segment<2>(2 * static_cast<Eigen::Index>(i)));
    if (err.size() >= kMax) halve();
  }

  const std::vector<Vec2>& track(std::size_t i) const { return tracks_[i]; }

  int k = 0, rows = 0;
  double time = 0, e = 0, e_px = 0, e_max = 0, v_max = 0, w_max = 0;
  Twist v = Twist::Zero();
  VecX uv, z, zhat, zstd;
  std::vector<double> err;

 private:
  template <class T>
  static void keep_even(std::vector<T>& x) {
    std::size_t j = 0;
    for (std::size_t i = 0; i < x.size(); i += 2) x[j++] = x[i];
    x.resize(j);
  }
  void halve() {
    keep_even(err);
    for (auto& t : tracks_) keep_even(t);
    stride_ *= 2;
  }

  TraceSink& next_;
  std::vector<std::vector<Vec2>> tracks_;
  std::size_t seen_ = 0, stride_ = 1;
};

// ---- a screen of styled cells ----------------------------------------------

enum Color : std::uint8_t { kDefault = 0, kRed = 1, kGreen, kYellow, kBlue, kMagenta, kCyan, kWhite, kGrey = 8 };
constexpr std::array<Color, 6> kPointColors = {kCyan, kMagenta, kYellow, kGreen, kBlue, kRed};

struct Style {
  Color fg = kDefault;
  bool bold = false;
  bool operator==(const Style&) const = default;
};

struct Cell {
  char32_t ch = U' ';
  Style style;
};

class Canvas {
 public:
  Canvas(int cols, int rows) : cols_(cols), rows_(rows), cells_(static_cast<std::size_t>(cols * rows)) {}
  int cols() const { return cols_; }
  int rows() const { return rows_; }

  void put(int r, int c, char32_t ch, Style s = {}) {
    if (r < 0 || c < 0 || r >= rows_ || c >= cols_) return;
    cells_[static_cast<std::size_t>(r * cols_ + c)] = {ch, s};
  }
  /// Writes UTF-8 text from (r, c), one cell per code point, clipped at `max_c`.
  int text(int r, int c, std::string_view s, Style st = {}, int max_c = std::numeric_limits<int>::max()) {
    for (std::size_t i = 0; i < s.size();) {
      const auto b = static_cast<unsigned char>(s[i]);
      const int len = b < 0x80 ? 1 : b < 0xE0 ? 2 : b < 0xF0 ? 3 : 4;
      char32_t cp = len == 1 ? b : b & (0x3F >> (len - 1));
      for (int j = 1; j < len && i + static_cast<std::size_t>(j) < s.size(); ++j)
        cp = (cp << 6) | (static_cast<unsigned char>(s[i + static_cast<std::size_t>(j)]) & 0x3F);
      i += static_cast<std::size_t>(len);
      if (c < max_c) put(r, c, cp, st);
      ++c;
    }
    return c;
  }

  /// Home, every row (cleared to its end), no trailing newline so nothing scrolls.
  std::string render(bool color) const {
    std::string out = "\x1b[H";
    for (int r = 0; r < rows_; ++r) {
      Style cur;
      for (int c = 0; c < cols_; ++c) {
        const Cell& cell = cells_[static_cast<std::size_t>(r * cols_ + c)];
        if (color && !(cell.style == cur)) {
          out += "\x1b[0";
          if (cell.style.bold) out += ";1";
          if (cell.style.fg == kGrey) out += ";90";
          else if (cell.style.fg != kDefault) out += fmt::format(";{}", 30 + cell.style.fg);
          out += 'm';
          cur = cell.style;
        }
        append_utf8(out, cell.ch);
      }
      if (color && !(cur == Style{})) out += "\x1b[0m";
      out += "\x1b[K";
      if (r + 1 < rows_) out += "\r\n";
    }
    return out;
  }

 private:
  static void append_utf8(std::string& out, char32_t cp) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }

  int cols_, rows_;
  std::vector<Cell> cells_;
};

struct Glyphs {
  char32_t h, v, tl, tr, bl, br, track, desired, bar, axis;
  std::array<char32_t, 9> level;  // empty .. full cell, for the error strip
  std::string_view dot, e_norm;
};
constexpr Glyphs kUnicode{U'─', U'│', U'┌', U'┐', U'└', U'┘', U'·', U'+', U'█', U'│',
                          {U' ', U'▁', U'▂', U'▃', U'▄', U'▅', U'▆', U'▇', U'█'}, " · ", "‖e‖"};
constexpr Glyphs kAscii{U'-', U'|', U'+', U'+', U'+', U'+', U'.', U'+', U'#', U'|',
                        {U' ', U' ', U'.', U'.', U'o', U'o', U'O', U'#', U'#'}, " | ", "|e|"};

char32_t point_label(std::size_t i) {
  if (i < 10) return U'0' + static_cast<char32_t>(i);
  if (i < 36) return U'a' + static_cast<char32_t>(i - 10);
  return U'*';
}

// ---- the view ---------------------------------------------------------------

constexpr std::array<double, 12> kSpeeds = {0.0625, 0.125, 0.25, 0.5, 1, 2, 4, 8, 16, 32, 64, 0};  // 0 = max

std::string speed_text(double mult, double dt) {
  if (mult == 0) return "max speed";
  return fmt::format("x{:g} ({:.3g} it/s)", mult, mult / dt);
}

void draw_box(Canvas& cv, int r0, int c0, int h, int w, const Glyphs& g, std::string_view title) {
  const Style dim{kGrey, false};
  for (int c = 1; c < w - 1; ++c) cv.put(r0, c0 + c, g.h, dim), cv.put(r0 + h - 1, c0 + c, g.h, dim);
  for (int r = 1; r < h - 1; ++r) cv.put(r0 + r, c0, g.v, dim), cv.put(r0 + r, c0 + w - 1, g.v, dim);
  cv.put(r0, c0, g.tl, dim), cv.put(r0, c0 + w - 1, g.tr, dim);
  cv.put(r0 + h - 1, c0, g.bl, dim), cv.put(r0 + h - 1, c0 + w - 1, g.br, dim);
  cv.text(r0, c0 + 2, fmt::format(" {} ", title), dim, c0 + w - 2);
}

struct ViewState {
  bool paused = false;
  double speed = 1;
};

std::string draw(const Config& cfg, const History& h, Status status, const ViewState& vs, const Glyphs& g, bool color) {
  const auto [W, H] = RawTerminal::size();
  Canvas cv(std::max(W, 20), std::max(H - 1, 8));
  const Style dim{kGrey, false}, bold{kDefault, true};
  const int n = static_cast<int>(h.z.size());

  // Title and status lines.
  int c = cv.text(0, 0, "ibvs watch", bold);
  c = cv.text(0, c, fmt::format("{}{}{}estimator {}{}k {}{}t {:.3f} s", g.dot, cfg.name, g.dot, cfg.estimator_type,
                                g.dot, h.k, g.dot, h.time));
  cv.text(0, c, fmt::format("{}{} {:.3e} ({:.4g} px)", g.dot, g.e_norm, h.e, h.e_px));
  const std::string state = status != Status::running ? std::string(to_string(status)) : vs.paused ? "paused" : "running";
  const Color state_color = status == Status::converged                          ? kGreen
                            : status == Status::running && !vs.paused             ? kCyan
                            : status == Status::running || status == Status::max_iterations ||
                                      status == Status::interrupted ? kYellow
                                                                    : kRed;
  c = cv.text(1, 0, state, Style{state_color, true});
  c = cv.text(1, c, fmt::format("  {}", speed_text(vs.speed, cfg.control.dt)));
  cv.text(1, c + 3, status == Status::running ? "space pause  s step  +/- speed  q quit" : "", dim);

  // Panel sizes: the image gets what the side panel leaves.
  constexpr int kPanel = 46, kStrip = 4;
  const bool side = cv.cols() >= kPanel + 30;
  const int avail_w = side ? cv.cols() - kPanel - 1 : cv.cols();
  const int below = side ? 0 : 8 + std::min(n, 6) + 1;
  const int avail_h = cv.rows() - 2 - (kStrip + 1) - 2 - below;
  const double aspect = static_cast<double>(cfg.camera.height) / cfg.camera.width;
  int gw = std::max(avail_w - 2, 4);
  int gh = static_cast<int>(std::lround(gw * aspect * 0.5));  // a cell is about twice as tall as wide
  if (gh > avail_h) gh = std::max(avail_h, 3), gw = std::max(static_cast<int>(std::lround(gh * 2 / aspect)), 4);
  gw = std::min(gw, std::max(avail_w - 2, 4));

  // Image plane: tracks, desired points, current points.
  const int r0 = 2;
  draw_box(cv, r0, 0, gh + 2, gw + 2, g, fmt::format("image {}x{} px", cfg.camera.width, cfg.camera.height));
  auto cell_of = [&](const Vec2& uv, int& r, int& cc) {
    if (!uv.allFinite()) return false;
    cc = static_cast<int>(std::floor(uv.x() / cfg.camera.width * gw));
    r = static_cast<int>(std::floor(uv.y() / cfg.camera.height * gh));
    if (cc < 0 || r < 0 || cc >= gw || r >= gh) return false;
    return true;
  };
  // Desired image (the same every trial of this config: s* projected at cdMo).
  std::vector<Vec2> desired;
  for (Eigen::Index i = 0; i < cfg.points.cols(); ++i) {
    const Vec3 X = cfg.cdMo.act(cfg.points.col(i));
    desired.push_back(cfg.camera.to_pixel(X.head<2>() / X.z()));
  }
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    const Style st{kPointColors[i % kPointColors.size()], false};
    int r, cc;
    for (const Vec2& p : h.track(i))
      if (cell_of(p, r, cc)) cv.put(r0 + 1 + r, 1 + cc, g.track, st);
  }
  for (std::size_t i = 0; i < desired.size(); ++i) {
    int r, cc;
    if (cell_of(desired[i], r, cc)) cv.put(r0 + 1 + r, 1 + cc, g.desired, Style{kPointColors[i % kPointColors.size()], true});
  }
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    int r, cc;
    if (h.rows > 0 && cell_of(h.uv.segment<2>(2 * static_cast<Eigen::Index>(i)), r, cc))
      cv.put(r0 + 1 + r, 1 + cc, point_label(i), Style{kPointColors[i % kPointColors.size()], true});
  }
  cv.text(r0 + gh + 1, gw - 26, " 0-9 current  + desired ", dim, gw + 1);

  // Error strip (log scale): the whole history squeezed into the width.
  const int sr = r0 + gh + 2;
  const int sw = std::max(gw + 2 - 10, 4);
  const double lo = std::log10(cfg.tolerance) - 0.3;
  const double hi = std::max(std::log10(std::max(h.e_max, cfg.tolerance)) + 0.05, lo + 1);
  cv.text(sr, 0, fmt::format("{} log scale, tolerance {:g}", g.e_norm, cfg.tolerance), dim);
  cv.text(sr + 1, 0, fmt::format("{:>8.1e}", std::pow(10, hi)), dim);
  cv.text(sr + kStrip, 0, fmt::format("{:>8.1e}", std::pow(10, lo)), dim);
  for (int r = 0; r < kStrip; ++r) cv.put(sr + 1 + r, 9, g.axis, dim);
  const std::size_t N = h.err.size();
  for (int col = 0; col < sw && N > 0; ++col) {
    std::size_t idx;
    if (N <= static_cast<std::size_t>(sw)) {
      if (static_cast<std::size_t>(col) >= N) break;
      idx = static_cast<std::size_t>(col);
    } else {
      idx = static_cast<std::size_t>(col) * (N - 1) / static_cast<std::size_t>(sw - 1);
    }
    const double e = h.err[idx];
    const double f = e > 0 ? (std::log10(e) - lo) / (hi - lo) : 0;
    const int level = std::clamp(static_cast<int>(std::lround(f * 8 * kStrip)), 0, 8 * kStrip);
    const Style st{e < cfg.tolerance ? kGreen : kCyan, false};
    for (int r = 0; r < kStrip; ++r) {
      const int fill = std::clamp(level - (kStrip - 1 - r) * 8, 0, 8);
      cv.put(sr + 1 + r, 10 + col, g.level[static_cast<std::size_t>(fill)], st);
    }
  }

  // Velocities and depths: beside the image, or below the strip on a narrow terminal.
  int pr = side ? 2 : sr + kStrip + 2;
  const int pc = side ? avail_w + 1 : 0;
  cv.text(pr++, pc, "velocity (camera frame)", bold);
  constexpr std::array<const char*, 6> names = {"vx", "vy", "vz", "wx", "wy", "wz"};
  constexpr int kHalf = 8;
  for (int j = 0; j < 6; ++j, ++pr) {
    const double x = h.v[j];
    const double scale = j < 3 ? h.v_max : h.w_max;
    int cc = cv.text(pr, pc, fmt::format("{} {:+.3e} {} ", names[static_cast<std::size_t>(j)], x, j < 3 ? "m/s  " : "rad/s"));
    const int fill = scale > 0 ? static_cast<int>(std::lround(std::abs(x) / scale * kHalf)) : 0;
    cv.put(pr, cc + kHalf, g.axis, dim);
    for (int b = 1; b <= std::min(fill, kHalf); ++b)
      cv.put(pr, cc + kHalf + (x < 0 ? -b : b), g.bar, Style{j < 3 ? kBlue : kMagenta, false});
  }
  cv.text(pr++, pc, fmt::format("bars: |v| / {:.2e} m/s, |w| / {:.2e} rad/s", h.v_max, h.w_max), dim);
  ++pr;
  cv.text(pr++, pc, "depth per point (m)", bold);
  cv.text(pr++, pc, " #    true z     zhat      std   error", dim);
  const int last_row = cv.rows() - 1;
  for (int i = 0; i < n; ++i, ++pr) {
    if (pr >= last_row && i < n - 1) {
      cv.text(pr, pc, fmt::format("   ... {} more points", n - i), dim);
      break;
    }
    const std::size_t ui = static_cast<std::size_t>(i);
    const double err = 100.0 * std::abs(h.zhat[i] - h.z[i]) / h.z[i];
    cv.put(pr, pc + 1, point_label(ui), Style{kPointColors[ui % kPointColors.size()], true});
    cv.text(pr, pc + 2, fmt::format("  {:8.4f} {:8.4f} {:>8} {:6.2f}%", h.z[i], h.zhat[i],
                                    std::isfinite(h.zstd[i]) ? fmt::format("{:.4f}", h.zstd[i]) : "-", err));
  }
  return cv.render(color);
}

/// Not a terminal: every row still goes to the trace; one progress line every 10 iterations.
TrialResult plain_trial(const Config& cfg, Workspace& ws, const TrialSetup& setup, TraceSink& sink) {
  History h(sink, ws.n);
  Trial t(cfg, ws, setup);
  // A stdout that refuses the lines does not stop the trial: its trace is the
  // product. The failure is said once and the run exits 1 (guarded()).
  bool out_failed = false;
  auto out = [&](const std::string& text) {
    if (out_failed) return;
    try {
      oprint_text(text);
    } catch (const StdoutError& e) {
      out_failed = true;
      report_stdout_error(e.error());
    }
  };
  out(fmt::format("{:>7} {:>9} {:>11} {:>10} {:>10} {:>10} {:>9}\n", "k", "time", "error_norm", "error_px",
                  "|v| m/s", "|w| rad/s", "depth_%"));
  auto line = [&] {
    out(fmt::format("{:>7} {:>9.3f} {:>11.4e} {:>10.4g} {:>10.3e} {:>10.3e} {:>9.3f}\n", h.k, h.time, h.e, h.e_px,
                    h.v.head<3>().norm(), h.v.tail<3>().norm(), t.last_row().depth_error_pct.first));
  };
  int printed = -1;
  while (true) {
    if (stop_requested().load()) t.interrupt();
    const Status s = t.step(&h);
    if (h.rows > 0 && h.k != printed && (h.k % 10 == 0 || s != Status::running)) line(), printed = h.k;
    if (s != Status::running) break;
  }
  if (h.rows > 0 && printed != h.k) line();
  errno = 0;
  if (std::fflush(stdout) != 0 && !out_failed) report_stdout_error(errno);
  return t.result();
}

}  // namespace

TrialResult watch_trial(const Config& cfg, Workspace& ws, const TrialSetup& setup, TraceSink& sink,
                        const WatchOptions& opt) {
  if (::isatty(STDOUT_FILENO) != 1) return plain_trial(cfg, ws, setup, sink);

  const Glyphs& g = utf8_locale() ? kUnicode : kAscii;
  History h(sink, ws.n);
  Trial t(cfg, ws, setup);
  ViewState vs;
  std::size_t speed_i = kSpeeds.size() - 1;  // 0 asks for the last level, max speed
  if (opt.speed > 0) {
    speed_i = 0;  // else the level nearest to the one asked for
    for (std::size_t i = 1; i + 1 < kSpeeds.size(); ++i)
      if (std::abs(std::log(kSpeeds[i] / opt.speed)) < std::abs(std::log(kSpeeds[speed_i] / opt.speed))) speed_i = i;
  }
  vs.speed = kSpeeds[speed_i];

  RawTerminal term(opt.color);
  const auto frame_period = std::chrono::milliseconds(33);
  auto last_tick = Clock::now();
  auto last_draw = Clock::time_point{};
  double credit = 1;  // iterations owed to the clock; the first one runs at once
  bool changed = true;
  auto show = [&] {
    const std::string frame = draw(cfg, h, t.status(), vs, g, opt.color);
    // A terminal that refuses frames does not stop the trial (its trace is the
    // product); the failure is said once, with its errno, and the run exits 1.
    errno = 0;
    if ((std::fwrite(frame.data(), 1, frame.size(), stdout) != frame.size() || std::fflush(stdout) != 0) && errno)
      report_stdout_error(errno);
    last_draw = Clock::now();
    changed = false;
  };

  while (true) {
    if (stop_requested().load()) t.interrupt();
    if (t.status() != Status::running) break;
    const double rate = vs.speed > 0 ? vs.speed / cfg.control.dt : 0;  // iterations per second, 0 = max
    int wait_ms = 0;
    if (vs.paused) wait_ms = 100;
    else if (rate > 0 && credit < 1) wait_ms = std::clamp(static_cast<int>((1 - credit) / rate * 1e3), 0, 33);
    if (changed || g_redraw) wait_ms = 0;

    bool step_once = false;
    for (char key : term.read_keys(wait_ms)) {
      switch (key) {
        case ' ': vs.paused = !vs.paused; break;
        case 's': case 'S': vs.paused = true, step_once = true; break;
        case '+': case '=': speed_i = std::min(speed_i + 1, kSpeeds.size() - 1); break;
        case '-': case '_': speed_i = speed_i > 0 ? speed_i - 1 : 0; break;
        case 'q': case 'Q': case '\x03': t.interrupt(); break;
        default: continue;
      }
      vs.speed = kSpeeds[speed_i];
      changed = true;
    }
    if (t.status() != Status::running) break;

    const auto now = Clock::now();
    const double elapsed = std::chrono::duration<double>(now - last_tick).count();
    last_tick = now;
    if (step_once) {
      t.step(&h), changed = true;
    } else if (!vs.paused) {
      const auto budget = now + std::chrono::milliseconds(30);  // keep the view and the keys responsive
      if (rate == 0) {
        while (t.status() == Status::running && Clock::now() < budget) t.step(&h), changed = true;
      } else {
        credit = std::min(credit + elapsed * rate, 1 + rate * 0.1);
        while (credit >= 1 && t.status() == Status::running) {
          t.step(&h), changed = true, credit -= 1;
          if (Clock::now() >= budget) {
            credit = std::min(credit, 1.0);
            break;
          }
        }
      }
    } else {
      credit = 0;
    }
    if (g_redraw) g_redraw = 0, std::fputs("\x1b[2J", stdout), changed = true;
    if (changed && Clock::now() - last_draw >= frame_period) show();
  }
  show();
  std::fputs("\n", stdout);
  std::fflush(stdout);
  return t.result();
}

}  // namespace ibvs::app
