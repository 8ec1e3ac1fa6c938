#pragma once
// Command-line validators whose messages say what was expected and what was
// found (CLI11's Range says only "Value abc not in range 1 to 1000000000").
#include <charconv>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

namespace ibvs::app {

/// How --help shows the range [lo, hi]: "1 to 4096"; an upper bound beyond
/// any count typed by hand (the largest trial index) is left out: "non-negative".
inline std::string integer_range_words(long long lo, long long hi) {
  if (hi < 1'000'000'000'000'000LL) return fmt::format("{} to {}", lo, hi);
  if (lo == 0) return "non-negative";
  if (lo == 1) return "positive";
  return fmt::format("at least {}", lo);
}

/// A whole number in [lo, hi]: "expected a whole number from 1 to 1000000000, found \"abc\"".
inline CLI::Validator integer_in(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        long long x = 0;
        const char* end = s.data() + s.size();
        const auto [p, ec] = std::from_chars(s.data() + (!s.empty() && s[0] == '+'), end, x);
        const std::string expected = fmt::format("expected a whole number from {} to {}", lo, hi);
        const std::string shown = s.size() > 40 ? s.substr(0, 37) + "..." : s;
        if (ec == std::errc::result_out_of_range) return fmt::format("{}, found {} (out of range)", expected, shown);
        if (ec != std::errc() || p != end) return fmt::format("{}, found \"{}\"", expected, shown);
        if (x < lo || x > hi) return fmt::format("{}, found {}", expected, x);
        return {};
      },
      integer_range_words(lo, hi));
}

}  // namespace ibvs::app
