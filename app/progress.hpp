#pragma once
// A live progress line on stderr for long runs: done/total, rate, ETA and
// successes so far. Shown only when stderr is a terminal and not --quiet.
#include <chrono>
#include <cstdint>
#include <string>

namespace ibvs::app {

class Progress {
 public:
  /// enabled: show_progress(quiet) for the usual rule.
  Progress(std::uint64_t total, bool enabled, std::string label = "");
  ~Progress() { finish(); }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Redraws at most ~8 times a second (cheap to call for every row).
  void update(std::uint64_t done, std::uint64_t successes);
  /// Clears the line (once).
  void finish();

  /// The text of the line (a pure function, tested in tests/unit/test_progress.cpp):
  /// "1200/10000 trials  600/s  ETA 15 s  converged 1100 (91.7 %)"; the rate to three
  /// digits below 100/s; the ETA (remaining / rate) in s, then "M min SS s", then hours;
  /// "--" before the first trial.
  static std::string format(std::uint64_t done, std::uint64_t total, std::uint64_t successes, double elapsed_s);

 private:
  std::uint64_t total_;
  bool enabled_, shown_ = false;
  std::string label_;
  std::chrono::steady_clock::time_point t0_, last_;
};

/// stderr is a terminal and not quiet.
bool show_progress(bool quiet);

}  // namespace ibvs::app
