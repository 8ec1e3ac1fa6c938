// `ibvs run --watch`: the playback. It steps the trial at the chosen speed
// (keys: space pause, s step, +/- speed, q quit) and redraws the frame in
// place at most 30 times a second; off a terminal, plain progress lines. The
// terminal, the canvas and the frame are in watch_terminal, watch_canvas and
// watch_draw.
#include "watch.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include <fmt/format.h>

#include "common.hpp"
#include "watch_canvas.hpp"
#include "watch_draw.hpp"
#include "watch_terminal.hpp"

namespace ibvs::app {

namespace {

using Clock = std::chrono::steady_clock;

/// Not a terminal: every row still goes to the trace; one progress line every 10 iterations.
TrialResult plain_trial(const Config& cfg, Workspace& ws, const TrialSetup& setup, TraceSink& sink) {
  watch::History h(sink, ws.n);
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

  using namespace watch;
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
    const std::string frame = draw(cfg, h, t.status(), vs, g, opt.color, RawTerminal::size());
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
    if (changed || redraw_pending()) wait_ms = 0;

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
    if (take_redraw()) std::fputs("\x1b[2J", stdout), changed = true;
    if (changed && Clock::now() - last_draw >= frame_period) show();
  }
  show();
  std::fputs("\n", stdout);
  std::fflush(stdout);
  return t.result();
}

}  // namespace ibvs::app
