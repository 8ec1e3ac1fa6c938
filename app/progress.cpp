#include "progress.hpp"

#include <cmath>
#include <cstdio>

#include <fmt/format.h>
#include <unistd.h>

#include "common.hpp"

namespace ibvs::app {

bool show_progress(bool quiet) { return !quiet && ::isatty(STDERR_FILENO) == 1; }

Progress::Progress(std::uint64_t total, bool enabled, std::string label)
    : total_(total), enabled_(enabled), label_(std::move(label)), t0_(std::chrono::steady_clock::now()), last_(t0_) {}

std::string Progress::format(std::uint64_t done, std::uint64_t total, std::uint64_t successes, double elapsed) {
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0;
  std::string eta = "--";  // nothing done yet: no rate to tell
  if (done >= total) {
    eta = "0 s";
  } else if (rate > 0) {
    const double s = static_cast<double>(total - done) / rate;
    const auto whole = static_cast<long long>(std::llround(s));
    eta = s < 120    ? fmt::format("{} s", whole)
          : s < 7200 ? fmt::format("{} min {:02} s", whole / 60, whole % 60)
                     : fmt::format("{:.1f} h", s / 3600);
  }
  // Slow trials (a sweep of long ones) still show a rate: three digits below 100/s.
  const std::string r = rate >= 100 ? fmt::format("{:.0f}", rate) : fmt::format("{:.3g}", rate);
  return fmt::format("{}/{} trials  {}/s  ETA {}  converged {} ({:.1f} %)", done, total, r, eta, successes,
                     done ? 100.0 * static_cast<double>(successes) / static_cast<double>(done) : 0.0);
}

void Progress::update(std::uint64_t done, std::uint64_t successes) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (shown_ && now - last_ < std::chrono::milliseconds(125) && done < total_) return;
  last_ = now;
  shown_ = true;
  const double elapsed = std::chrono::duration<double>(now - t0_).count();
  eprint("\r\033[K{}{}", label_.empty() ? "" : label_ + "  ", format(done, total_, successes, elapsed));
}

void Progress::finish() {
  if (!enabled_ || !shown_) return;
  eprint_text("\r\033[K");
  shown_ = false;
  enabled_ = false;
}

}  // namespace ibvs::app
