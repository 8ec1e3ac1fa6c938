// The JSON loader's bounds on hostile text (docs/config-limits.md): millions
// of values parse in one linear pass, problems are listed up to a bound and
// counted beyond it, NaN and Infinity and text that is not UTF-8 are named,
// echoed keys are clipped; and the quaternion of a config is normalized
// without overflow.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

#include "ibvs/config/diagnostics.hpp"
#include "ibvs/config/json_text.hpp"
#include "ibvs/config/reader.hpp"
#include "ibvs/geometry/rotation.hpp"

using ibvs::config::JsonError;
using ibvs::config::JsonFault;
using nlohmann::json;

namespace {

JsonError error_of(const std::string& text) {
  try {
    ibvs::config::parse_json_text(text, "t.json");
  } catch (const JsonError& e) {
    return e;
  }
  FAIL("parsed without error: " << text.substr(0, 80));
  throw std::logic_error("unreachable");
}

/// n copies of item separated by commas.
std::string repeated(const std::string& item, std::size_t n) {
  std::string s;
  s.reserve((item.size() + 1) * n);
  for (std::size_t i = 0; i < n; ++i) (s += i ? "," : "") += item;
  return s;
}

/// 1-based "line L, column C" of offset, counted here.
std::string at(const std::string& text, std::size_t offset) {
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i < offset; ++i) text[i] == '\n' ? (++line, col = 1) : ++col;
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

}  // namespace

TEST_CASE("json limits: 2 million objects in an array, at any depth, give the whole tree", "[config][limits][json]") {
  // A quadratic parser (one that scans the enclosing array at the end of
  // every object) needs about 11 minutes for this; linear, it is about a second.
  constexpr std::size_t n = 2000000;
  const std::string objects = repeated("{}", n);
  const json top = ibvs::config::parse_json_text("[" + objects + "]", "t.json");
  REQUIRE(top.is_array());
  CHECK(top.size() == n);
  CHECK(top.front() == json::object());
  CHECK(top.back() == json::object());
  // Deeper, and as a command-line VALUE (the same pass): half a million each
  // keeps the test short under a sanitizer.
  const std::string some = repeated("{}", n / 4);
  const json inner = ibvs::config::parse_json_text("{\"x\": {\"y\": [" + some + "]}}", "t.json");
  CHECK(inner["x"]["y"].size() == n / 4);
  const auto value = ibvs::config::parse_json_value("[" + some + "]", "t.json", "--set v");
  REQUIRE(value);
  CHECK(value->size() == n / 4);
}

TEST_CASE("json limits: the tree is the one nlohmann builds", "[config][limits][json]") {
  const std::string text = R"(// a comment
  {"a": [1, -2, 3.5, 18446744073709551615, "s\u00e9", true, false, null, {}, []],
   /* another */ "b": {"c": {"d": [[[]]]}}, "e": 1e-999})";
  CHECK(ibvs::config::parse_json_text(text, "t.json") == json::parse(text, nullptr, true, /*ignore_comments=*/true));
  CHECK(ibvs::config::parse_json_text("3", "t.json") == 3);
  CHECK(ibvs::config::parse_json_text("\"x\"", "t.json") == "x");
}

TEST_CASE("json limits: a million duplicate keys or overflows: twenty listed, the rest counted", "[config][limits][json]") {
  constexpr std::size_t n = 1000000;
  JsonError e = error_of("{" + repeated("\"a\":1", n) + "}");
  CHECK(e.fault() == JsonFault::duplicate_key);
  REQUIRE(e.items().size() == 21);
  CHECK(e.items()[0].path == "/a");
  CHECK_THAT(e.items()[0].message, Catch::StartsWith("duplicate key \"a\" at line 1, column 8 (first at line 1, column 2)"));
  CHECK(e.items()[20].message == "and " + std::to_string(n - 1 - 20) + " more duplicate keys (not listed)");

  e = error_of("[" + repeated("1e999", n) + "]");
  CHECK(e.fault() == JsonFault::number_range);
  REQUIRE(e.items().size() == 21);
  CHECK(e.items()[3].path == "/3");
  CHECK_THAT(e.items()[3].message, Catch::StartsWith("line 1, column 20: number out of range: 1e999"));
  CHECK(e.items()[20].message == "and " + std::to_string(n - 20) + " more numbers beyond a double (not listed)");
}

TEST_CASE("json limits: NaN and Infinity name their key path, line and column", "[config][limits][json]") {
  for (const std::string literal : {"NaN", "nan", "Infinity", "-Infinity", "+Infinity", "inf", "-inf"}) {
    const std::string text = "{\n  \"control\": {\"dt\": 0.04,\n    \"gain\": " + literal + "}\n}";
    const JsonError e = error_of(text);
    INFO(e.what());
    CHECK(e.fault() == JsonFault::syntax);
    REQUIRE(e.items().size() == 1);
    CHECK(e.items()[0].path == "/control/gain");
    CHECK(e.items()[0].message == at(text, text.find(literal)) + ": " + literal + " is not JSON; write a number");
  }
  const JsonError e = error_of("[1, 2, [3, NaN]]");
  CHECK(e.items()[0].path == "/2/1");
  // A word that only starts like one is an ordinary syntax error.
  CHECK_THAT(error_of("{\"a\": nano}").what(), Catch::Contains("malformed JSON"));
}

TEST_CASE("json limits: syntax errors give the key path where the text stops being JSON", "[config][limits][json]") {
  JsonError e = error_of("{\"a\": {\"b\": [1, 2,, 3]}}");
  CHECK(e.fault() == JsonFault::syntax);
  CHECK(e.items()[0].path == "/a/b/2");
  CHECK_THAT(e.items()[0].message, Catch::StartsWith("line 1, column 19: malformed JSON"));
  e = error_of("{\"a\": 1, b: 2}");  // between two keys: the object's path (here the root)
  CHECK(e.items()[0].path.empty());
  e = error_of("{\"a\": {\"b\": 1");  // cut short
  CHECK(e.items()[0].path == "/a/b");
  CHECK_THAT(e.items()[0].message, Catch::Contains("unexpected end of input"));
  e = error_of("  \n ");
  CHECK(e.items()[0].message == "is empty; expected a JSON value");
}

TEST_CASE("json limits: NUL bytes and UTF-16 or UTF-32 marks are named, a UTF-8 mark is skipped", "[config][limits][json]") {
  using namespace std::string_literals;
  JsonError e = error_of("{\0\"\0a\0\"\0:\0 \0001\0}\0"s);
  CHECK(e.fault() == JsonFault::encoding);
  CHECK(e.items()[0].message == "a NUL byte at line 1, column 2: the file is not UTF-8 text (UTF-16?)");
  e = error_of("\0{\0\"\0a\0\"\0:\0001\0}"s);
  CHECK(e.items()[0].message == "a NUL byte at line 1, column 1: the file is not UTF-8 text (UTF-16?)");
  e = error_of("{\"a\":\n [1, 2\0]}"s);
  CHECK(e.items()[0].message == "a NUL byte at line 2, column 7: the file is not UTF-8 text (binary data?)");
  CHECK_THAT(error_of("\xFF\xFE{\0}\0"s).what(), Catch::Contains("byte order mark of UTF-16 (little-endian) (FF FE)"));
  CHECK_THAT(error_of("\xFE\xFF\0{"s).what(), Catch::Contains("byte order mark of UTF-16 (big-endian) (FE FF)"));
  CHECK_THAT(error_of("\xFF\xFE\0\0{\0\0\0"s).what(), Catch::Contains("UTF-32 (little-endian) (FF FE 00 00)"));
  CHECK_THAT(error_of("\0\0\xFE\xFF\0\0\0{"s).what(), Catch::Contains("UTF-32 (big-endian) (00 00 FE FF)"));
  CHECK(error_of("\xFF\xFE{"s).fault() == JsonFault::encoding);
  // UTF-8's mark: accepted, and columns count from after it.
  CHECK(ibvs::config::parse_json_text("\xEF\xBB\xBF{\"a\": 1}", "t.json")["a"] == 1);
  CHECK_THAT(error_of("\xEF\xBB\xBF{\"a\": NaN}").items()[0].message, Catch::StartsWith("line 1, column 7: NaN"));
}

TEST_CASE("json limits: --set VALUEs keep their rules through the same pass", "[config][limits][json]") {
  using ibvs::config::parse_json_value;
  CHECK_FALSE(parse_json_value("NaN", "t.json", "--set x"));  // not JSON: the caller's string
  CHECK_FALSE(parse_json_value("[1, 2", "t.json", "--set x"));
  CHECK(parse_json_value("[1, {\"a\": null}]", "t.json", "--set x") == json::parse("[1, {\"a\": null}]"));
  // A number beyond a double: an error when the rest is JSON, whatever their count.
  const std::string many = "[" + repeated("1e999", 100) + "]";
  CHECK_THROWS_AS(parse_json_value(many, "t.json", "--set x"), JsonError);
  CHECK_FALSE(parse_json_value(many + "]", "t.json", "--set x"));
  try {
    parse_json_value("{\"a\": {\"k\": 1, \"k\": 2}}", "t.json", "--set x");
    FAIL("no error");
  } catch (const JsonError& e) {
    CHECK(e.fault() == JsonFault::duplicate_key);
    CHECK(e.items()[0].message == "--set x: duplicate key \"k\" in VALUE (at /a/k)");
  }
}

TEST_CASE("json limits: keys are echoed clipped, and a long key costs no edit distance", "[config][limits][json]") {
  using ibvs::config::clip;
  CHECK(clip("short") == "short");
  CHECK(clip(std::string(80, 'a')) == std::string(80, 'a'));
  CHECK(clip(std::string(100000, 'a')) == std::string(80, 'a') + "\u2026");
  CHECK(clip("a\x1b[2Jb") == "a\\x1b[2Jb");
  // 79 ASCII bytes, then a 2-byte character that does not fit whole: it is dropped, not cut.
  CHECK(clip(std::string(79, 'a') + "\u00e9\u00e9") == std::string(79, 'a') + "\u2026");
  CHECK(clip(std::string(78, 'a') + "\u00e9\u00e9") == std::string(78, 'a') + "\u00e9\u2026");
  const std::string shown = clip(std::string(100000, 'k'));
  CHECK(clip(shown) == shown);  // clipping twice changes nothing
  // A duplicate key of 100 KB in a message: its path and text clipped.
  const std::string key(100000, 'k');
  const JsonError e = error_of("{\"" + key + "\": 1, \"" + key + "\": 2}");
  CHECK(e.items()[0].path == "/" + shown);
  CHECK(std::string(e.what()).size() < 300);
  // nearest() skips candidates whose length alone is too far: instant for 16 MB.
  CHECK(ibvs::config::nearest(std::string(16 << 20, 'g'), {"gain", "dt"}).empty());
  CHECK(ibvs::config::nearest("gian", {"gain", "dt"}) == "gain");
}

TEST_CASE("json limits: a quaternion of 1e308 is normalized without overflow", "[geometry][limits]") {
  using ibvs::Mat3;
  using ibvs::Vec4;
  // [1, 1, 0, 0] / sqrt(2) = (cos 45, sin 45 x): 90 degrees about x.
  Mat3 rx90;
  rx90 << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  CHECK((ibvs::rotation::from_quaternion(Vec4(1e308, 1e308, 0, 0)) - rx90).cwiseAbs().maxCoeff() < 1e-15);
  CHECK((ibvs::rotation::from_quaternion(Vec4(1, 1, 0, 0)) - rx90).cwiseAbs().maxCoeff() < 1e-15);
  CHECK((ibvs::rotation::from_quaternion(Vec4(-1.7e308, -1.7e308, 0, 0)) - rx90).cwiseAbs().maxCoeff() < 1e-15);
  // And too small for its square: 1e-200 ^ 2 underflows to 0.
  CHECK((ibvs::rotation::from_quaternion(Vec4(1e-200, 1e-200, 0, 0)) - rx90).cwiseAbs().maxCoeff() < 1e-15);
  // 180 degrees about z, from the largest double.
  Mat3 rz180;
  rz180 << -1, 0, 0, 0, -1, 0, 0, 0, 1;
  CHECK((ibvs::rotation::from_quaternion(Vec4(0, 0, 0, 1.7976931348623157e308)) - rz180).cwiseAbs().maxCoeff() < 1e-15);
}
