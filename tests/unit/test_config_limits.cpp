// Hostile JSON input: size and nesting limits,
// duplicate keys, numbers beyond a double, non-finite poses, and the reader's
// own programming errors. Every refusal is a ConfigError that names the file,
// the key path, and the line and column; none is a library's exception text.
#include <catch2/catch.hpp>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "ibvs/scenario/config.hpp"
#include "ibvs/config/diagnostics.hpp"
#include "ibvs/config/json_text.hpp"
#include "ibvs/config/reader.hpp"
#include "support/cli.hpp"

using ibvs::config::ConfigError;
using ibvs::config::JsonError;
using ibvs::config::JsonFault;
using ibvs::config::kMaxJsonBytes;
using ibvs::config::kMaxJsonDepth;
using nlohmann::json;

namespace {

/// `levels` nested arrays around a 1.
std::string nested(std::size_t levels) { return std::string(levels, '[') + "1" + std::string(levels, ']'); }

/// The fault of parsing text, or nullopt when it parses.
std::optional<JsonFault> fault_of(const std::string& text) {
  try {
    ibvs::config::parse_json_text(text, "t.json");
  } catch (const JsonError& e) {
    return e.fault();
  }
  return std::nullopt;
}

/// The error parsing text throws (FAILs when it parses).
JsonError error_of(const std::string& text, const std::string& file = "t.json") {
  try {
    ibvs::config::parse_json_text(text, file);
  } catch (const JsonError& e) {
    return e;
  }
  FAIL("parsed without error: " << text.substr(0, 80));
  throw std::logic_error("unreachable");
}

/// 1-based line and column of the first occurrence of needle (computed here, by counting).
std::string where(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  REQUIRE(at != std::string::npos);
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i < at; ++i) text[i] == '\n' ? (++line, col = 1) : ++col;
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

std::string good_text() {
  return R"({
  "camera": {"fx": 1000, "fy": 1000, "cx": 320, "cy": 240, "width": 640, "height": 480},
  "points": [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]],
  "initial_pose": {"translation": [0.1, 0.2, 2.0], "thetau_deg": [10, 20, 30]},
  "desired_pose": {"translation": [0.0, 0.0, 1.0], "thetau_deg": [0, 0, 0]}
})";
}

}  // namespace

TEST_CASE("nesting: the documented limit is accepted, one more level is refused with its position", "[config][limits]") {
  CHECK_FALSE(fault_of(nested(static_cast<std::size_t>(kMaxJsonDepth))));
  const std::string deeper = "{\n  \"a\": " + nested(static_cast<std::size_t>(kMaxJsonDepth));
  const JsonError e = error_of(deeper + "}");
  CHECK(e.fault() == JsonFault::too_deep);
  // The 64th bracket of the array is the 65th container: line 2, column 8 + 63.
  CHECK_THAT(e.what(), Catch::Contains("line 2, column " + std::to_string(8 + kMaxJsonDepth - 1)));
  CHECK_THAT(e.what(), Catch::Contains("deeper than 64 levels") && Catch::StartsWith("t.json: /a/0/0"));
}

TEST_CASE("nesting of 100000 levels is refused without building the tree", "[config][limits]") {
  // Today's crash: the DOM's recursive copy overflows the stack. The scan stops
  // at the first bracket past the limit, so this takes no time and no memory.
  const std::string text = "{\"seed\": " + nested(100000) + "}";
  CHECK(fault_of(text) == JsonFault::too_deep);
  CHECK(fault_of(nested(100000)) == JsonFault::too_deep);
  // Unbalanced too (only opening brackets: the parser never gets to the end).
  CHECK(fault_of(std::string(100000, '[')) == JsonFault::too_deep);
  CHECK(fault_of(std::string(100000, '{')) != std::nullopt);
}

TEST_CASE("brackets inside strings and comments do not count as nesting", "[config][limits]") {
  const std::string many(1000, '[');
  CHECK_FALSE(fault_of("{\"s\": \"" + many + "\"}"));
  CHECK_FALSE(fault_of("{\"s\": \"\\\"" + many + "\"}"));  // an escaped quote does not end the string
  CHECK_FALSE(fault_of("// " + many + "\n{\"a\": 1}"));
  CHECK_FALSE(fault_of("/* " + many + " */ {\"a\": 1}"));
}

TEST_CASE("a text larger than the size limit is refused before parsing", "[config][limits]") {
  std::string big(kMaxJsonBytes - 1, ' ');
  big += "{}";  // one byte over
  const JsonError e = error_of(big);
  CHECK(e.fault() == JsonFault::too_large);
  CHECK_THAT(e.what(), Catch::Contains(std::to_string(kMaxJsonBytes + 1) + " bytes") && Catch::Contains("16 MiB"));
  big.pop_back();
  big.back() = '0';  // exactly the limit: parses
  CHECK_FALSE(fault_of(big));
}

TEST_CASE("read_json: a directory, a missing file, an endless device, a large file", "[config][limits]") {
  ibvs::test::TempDir dir;
  auto refused = [](const std::string& path) -> JsonError {
    try {
      ibvs::config::read_json(path);
    } catch (const JsonError& e) {
      return e;
    }
    FAIL("read without error: " << path);
    throw std::logic_error("unreachable");
  };
  const JsonError d = refused(dir.path().string());
  CHECK_THAT(d.what(), Catch::Contains("is a directory") && !Catch::Contains("malformed"));
  CHECK_THAT(refused((dir / "missing.json").string()).what(), Catch::Contains("no such file"));
  std::filesystem::create_symlink(dir / "gone.json", dir / "link.json");
  CHECK_THAT(refused((dir / "link.json").string()).what(), Catch::Contains("symbolic link"));
  // /dev/zero never ends: a device is no config file, refused before it is read.
  const JsonError z = refused("/dev/zero");
  CHECK(z.fault() == JsonFault::not_a_file);
  CHECK_THAT(z.what(), Catch::StartsWith("/dev/zero: is a character device, not a regular file; expected a JSON file"));
  const std::string large = dir.write("large.json", std::string(kMaxJsonBytes + 10, ' ') + "{}");
  CHECK_THAT(refused(large).what(), Catch::Contains(std::to_string(kMaxJsonBytes + 12) + " bytes"));
}

TEST_CASE("duplicate keys name the key path and both lines", "[config][limits]") {
  const std::string text =
      "{\n"
      "  \"control\": {\n"
      "    \"gain\": 0.5,\n"
      "    \"dt\": 0.04,\n"
      "    \"gain\": 0.8\n"
      "  },\n"
      "  \"sweep\": {\"vary\": [{\"key\": \"a\", \"values\": [1]}, {\"key\": \"b\",\n"
      "                                                \"key\": \"c\", \"values\": [1]}]}\n"
      "}\n";
  const JsonError e = error_of(text, "dup.json");
  CHECK(e.fault() == JsonFault::duplicate_key);
  REQUIRE(e.items().size() == 2);
  CHECK(e.items()[0].path == "/control/gain");
  CHECK_THAT(e.items()[0].message, Catch::Contains("\"gain\" at line 5 (first at line 3)"));
  CHECK(e.items()[1].path == "/sweep/vary/1/key");
  CHECK_THAT(e.items()[1].message, Catch::Contains("at line 8 (first at line 7)"));
  CHECK_THAT(e.what(), Catch::StartsWith("dup.json: /control/gain: duplicate key"));
  // The same key in two objects is no duplicate; an escape spelling the same key is.
  CHECK_FALSE(fault_of(R"({"a": {"x": 1}, "b": {"x": 2}, "c": [{"x": 1}, {"x": 2}]})"));
  CHECK(fault_of(R"({"ab": 1, "a\u0062": 2})") == JsonFault::duplicate_key);
}

TEST_CASE("a number beyond a double names the key, line and column", "[config][limits]") {
  const std::string text = "{\n  \"control\": {\"dt\": 0.04, \"gain\": 1e999},\n  \"points\": [[-1e400, 0, 0]]\n}";
  const JsonError e = error_of(text, "big.json");
  CHECK(e.fault() == JsonFault::number_range);
  REQUIRE(e.items().size() == 2);
  CHECK(e.items()[0].path == "/control/gain");
  CHECK_THAT(e.items()[0].message, Catch::StartsWith(where(text, "1e999") + ": number out of range: 1e999"));
  CHECK(e.items()[1].path == "/points/0/0");
  CHECK_THAT(e.items()[1].message, Catch::StartsWith(where(text, "-1e400")));
  CHECK_THAT(e.what(), !Catch::Contains("json.exception") && !Catch::Contains("overflow parsing"));
  // An integer too long for any type overflows the same way; an underflow is 0.
  CHECK(fault_of("{\"seed\": 1" + std::string(400, '0') + "}") == JsonFault::number_range);
  CHECK(ibvs::config::parse_json_text("{\"x\": 1e-999}", "t.json")["x"] == 0.0);
}

TEST_CASE("syntax errors keep line and column and print no raw bytes", "[config][limits]") {
  const std::string text = "{\n  \"a\": \x01\xff\n}";
  const JsonError e = error_of(text);
  CHECK(e.fault() == JsonFault::syntax);
  CHECK_THAT(e.what(), Catch::Contains("line 2, column") && Catch::Contains("malformed JSON"));
  CHECK_THAT(e.what(), !Catch::Contains("json.exception"));
  for (char c : std::string(e.what())) CHECK((c == '\n' || (c >= 0x20 && c < 0x7f)));
}

TEST_CASE("config: --set values obey the same limits, and text that is not JSON stays a string", "[config][limits]") {
  json j = json::parse(good_text());
  auto message = [&](const std::string& assignment) -> std::string {
    try {
      ibvs::config::apply_override(j, assignment, "c.json");
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  CHECK_THAT(message("control.gain=1e999"), Catch::Contains("--set control.gain=1e999: number out of range"));
  CHECK_THAT(message("name=" + nested(100000)), Catch::Contains("deeper than 64 levels"));
  CHECK(message("name=" + nested(100000)).size() < 300);  // the value is not echoed whole
  CHECK_THAT(message(R"(estimator={"type": "true", "type": "gpf"})"), Catch::Contains("duplicate key \"type\""));
  std::string deep_path = "a";
  for (int i = 0; i < 100000; ++i) deep_path += ".a";
  CHECK_THAT(message(deep_path + "=1"), Catch::Contains("more than 64 keys"));
  CHECK(message("name=1e999x").empty());  // not JSON: the string "1e999x"
  CHECK(j["name"] == "1e999x");
  CHECK(message("name=[[1]").empty());
  CHECK(j["name"] == "[[1]");
}

TEST_CASE("config::load reports the limits through ConfigError with the file name", "[config][limits]") {
  ibvs::test::TempDir dir;
  std::string text = good_text();
  text.replace(text.find("\"camera\""), 0, "\"control\": {\"gain\": 1e999},\n  ");
  const std::string path = dir.write("c.json", text);
  try {
    ibvs::config::load(path);
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK_THAT(e.what(), Catch::StartsWith(path + ": /control/gain: " + where(text, "1e999") + ": number out of range"));
  }
}

TEST_CASE("non-finite results of the pose arithmetic are reported as such", "[config][limits]") {
  auto problems = [](const json& j) {
    try {
      ibvs::config::parse(j, "c.json");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  json j = json::parse(good_text());
  j["initial_pose"]["thetau_deg"] = {1e308, 0, 0};  // |theta u|^2 overflows: R is NaN
  CHECK_THAT(problems(j), Catch::Contains("/initial_pose: the rotation is not a finite matrix"));
  CHECK_THAT(problems(j), !Catch::Contains("nan"));
  j = json::parse(good_text());
  j["initial_pose"]["translation"] = {1e308, 0, 2};
  j["initial_pose"]["thetau_deg"] = {0, 0, 0};
  j["points"][0] = {1e308, 0, 0};  // R X + t = [2e308, 0, 2]: inf
  const std::string m = problems(j);
  CHECK_THAT(m, Catch::Contains("/initial_pose: point 0 at this pose overflows double arithmetic (X = [inf, 0, 2] m") &&
                    Catch::Contains("/points/0 = [1e+308, 0, 0]"));
  // Point 1 is finite in the camera frame, but fx x is not.
  CHECK_THAT(m, Catch::Contains("/initial_pose: point 1 at this pose overflows double arithmetic"));
  CHECK_THAT(m, !Catch::Contains("behind the camera") && !Catch::Contains("projects to"));
}

TEST_CASE("a key read but missing from its table is a logic_error, not a crash (Release too)", "[config][limits]") {
  using ibvs::config::Kind;
  const std::vector<ibvs::config::KeySpec> table = {{"a", Kind::number, "1", "a number"},
                                                     {"n", Kind::integer, "2", "an integer"}};
  const json obj = {{"a", 3.0}};
  ibvs::config::Diagnostics d;
  ibvs::config::ObjectReader r(&obj, "/blk", table, d);
  CHECK(r.number("a") == 3.0);
  try {
    r.number("b");
    FAIL("no error");
  } catch (const std::logic_error& e) {
    CHECK_THAT(e.what(), Catch::Contains("\"b\"") && Catch::Contains("/blk"));
  }
  CHECK_THROWS_AS(r.string("missing"), std::logic_error);
  CHECK_THROWS_AS(r.vec3("missing"), std::logic_error);
  CHECK_THROWS_AS(r.integer("a"), std::logic_error);  // read as the wrong kind
  CHECK_THROWS_AS(r.number("n"), std::logic_error);
  CHECK(d.empty());
}
