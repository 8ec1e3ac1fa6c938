#pragma once
// The config fuzz target, shared by the libFuzzer driver and the Catch2
// regression test (so every crash the fuzzer finds is replayed in CI).
//
// Input: lines starting with "@set " are --set overrides; the rest is the
// config's JSON text. A config that parses is run for a few iterations.
// Only ConfigError may escape the loader; anything else is a bug.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "ibvs/scenario/config.hpp"
#include "ibvs/config/diagnostics.hpp"
#include "ibvs/sim/trial.hpp"

namespace ibvs::fuzz {

inline int fuzz_config_one(const std::uint8_t* data, std::size_t size) {
  if (size > 8192) return 0;
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::string text;
  std::vector<std::string> sets;
  std::istringstream lines(input);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("@set ", 0) == 0) sets.push_back(line.substr(5));
    else text += line + '\n';
  }
  try {
    auto j = config::parse_json_text(text, "fuzz.json");
    for (const auto& s : sets) config::apply_override(j, s, "fuzz.json");
    Config c = config::parse(j, "fuzz.json");
    if (c.points.cols() > 64) return 0;          // keep each input cheap
    c.max_iterations = std::min(c.max_iterations, 20);
    Workspace ws(c);
    run_trial(c, ws, TrialSetup::nominal(c));
  } catch (const config::ConfigError&) {
    // expected for bad input
  }
  return 0;
}

}  // namespace ibvs::fuzz
