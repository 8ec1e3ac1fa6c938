#pragma once
// Test support for refusals of hostile input: where a needle stands in a
// text, and what every refusal shares.
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>

#include "support/cli.hpp"

namespace ibvs::test {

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
