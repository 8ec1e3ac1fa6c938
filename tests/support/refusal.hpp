#pragma once
// Test support for refusals of hostile input: where a needle stands in a
// text, and what every refusal shares.
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>

#include "support/cli.hpp"

namespace ibvs::test {

/// A valid config (ViSP's tutorial task, true depth) for the hostile inputs to break.
inline const std::string kGood = R"({"name": "h",
  "camera": {"fx": 840, "fy": 840, "cx": 320, "cy": 240, "width": 640, "height": 480},
  "points": [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]],
  "initial_pose": {"translation": [0.15, -0.1, 1.0], "thetau_deg": [10, -10, 50]},
  "desired_pose": {"translation": [0, 0, 0.75], "thetau_deg": [0, 0, 0]},
  "control": {"gain": 0.5, "dt": 0.04, "max_iterations": 2000, "tolerance": 0.01},
  "estimator": {"type": "true"}
})";

/// "line L, column C" of the first occurrence of needle, counted here.
inline std::string where(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  REQUIRE(at != std::string::npos);
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i < at; ++i) text[i] == '\n' ? (++line, col = 1) : ++col;
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

/// What every refusal shares: exit 2, no crash or library text, nothing in out.
inline void refused(const RunResult& r, const std::filesystem::path& out) {
  INFO(r.out);
  CHECK(r.status == 2);
  CHECK_THAT(r.out, !Catch::Contains("json.exception") && !Catch::Contains("std::") &&
                        !Catch::Contains("terminate") && !Catch::Contains("what()"));
  CHECK_FALSE(std::filesystem::exists(out));
}

}  // namespace ibvs::test
