// Hostile config input through the real binary: files of millions of values,
// paths that are not regular files, text that is not UTF-8, NaN and Infinity,
// keys of 100 KB, and a quaternion whose norm overflows. Each refusal exits
// with status 2 at once, names the file, the key path and what was found, and
// writes nothing.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <sys/stat.h>

#include "support/cli.hpp"
#include "support/refusal.hpp"

using namespace ibvs::test;
namespace fs = std::filesystem;

namespace {

/// `ibvs ARGS` stopped after `seconds` (status 124 then): a refusal must come
/// at once, and a blocked or quadratic run fails the test instead of hanging it.
RunResult run_bounded(const std::string& args, int seconds) {
  return run_shell("timeout " + std::to_string(seconds) + " " + q(std::string(IBVS_BINARY)) + " " + args +
                   " </dev/null");
}

/// n empty objects separated by commas.
std::string empty_objects(std::size_t n) {
  std::string s;
  s.reserve(3 * n);
  for (std::size_t i = 0; i < n; ++i) s += i ? ",{}" : "{}";
  return s;
}

/// text as UTF-16 (every byte of ASCII text followed, or preceded, by a NUL).
std::string utf16(const std::string& text, bool little_endian) {
  std::string out;
  for (char c : text) out += little_endian ? std::string{c, '\0'} : std::string{'\0', c};
  return out;
}

}  // namespace

TEST_CASE("hostile input: 2 million objects are read in linear time", "[cli][hostile]") {
  // A parser that scans the enclosing array at the end of every object (as
  // nlohmann's callback parser does) takes 0.4 / 1.6 / 4.2 s for 40k / 80k /
  // 160k objects, so about 11 minutes for 2 million. Linear, it is about 2 s
  // in Release; the bound of 120 s leaves room for a sanitizer build on a busy
  // machine.
  TempDir d;
  constexpr std::size_t n = 2000000;
  const std::string bare = d.write("objects.json", "[" + empty_objects(n) + "]");
  RunResult r = run_bounded("validate " + q(bare), 120);
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::StartsWith(bare + ": expected a JSON object, found an array of " + std::to_string(n)));

  // Inside a valid config ("$comment" may hold anything): accepted, not just refused quickly.
  std::string text = kGood;
  text.insert(text.size() - 1, ", \"$comment\": [" + empty_objects(n) + "]");
  const std::string inside = d.write("inside.json", text);
  r = run_bounded("validate " + q(inside), 120);
  INFO(r.out);
  CHECK(r.status == 0);
  CHECK_THAT(r.out, Catch::StartsWith(inside + ": ok (4 points"));
}

TEST_CASE("hostile input: a FIFO, a device or a link to one is refused at once", "[cli][hostile]") {
  TempDir d;
  const fs::path fifo = d / "x.json";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  fs::create_symlink(fifo, d / "link.json");
  // Nothing ever writes to the FIFO: reading it would block forever (timeout: 124).
  for (const char* cmd : {"validate", "run", "mc"}) {
    const std::string out = std::string(cmd) == "validate" ? "" : " --out " + q(d / "o");
    RunResult r = run_bounded(std::string(cmd) + " " + q(fifo) + out, 30);
    refused(r, d / "o");
    CHECK_THAT(r.out, Catch::StartsWith(fifo.string() + ": is a FIFO, not a regular file; expected a JSON file"));
    r = run_bounded(std::string(cmd) + " " + q(d / "link.json") + out, 30);
    refused(r, d / "o");
    CHECK_THAT(r.out, Catch::StartsWith((d / "link.json").string() +
                                        ": is a symbolic link to a FIFO, not a regular file; expected a JSON file"));
  }
  RunResult r = run_bounded("validate /dev/null", 30);
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::StartsWith("/dev/null: is a character device, not a regular file; expected a JSON file"));
  // A regular file through a symbolic link is read as usual.
  fs::create_symlink(d.write("good.json", kGood), d / "good-link.json");
  r = run_bounded("validate " + q(d / "good-link.json"), 30);
  CHECK(r.status == 0);
}

TEST_CASE("hostile input: UTF-16, UTF-32 and NUL bytes are named, a UTF-8 byte order mark is accepted", "[cli][hostile]") {
  TempDir d;
  // UTF-16 with a byte order mark, either order.
  RunResult r = run_ibvs("validate " + q(d.write("le.json", "\xFF\xFE" + utf16(kGood, true))));
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::StartsWith((d / "le.json").string() + ": the file starts with the byte order mark of "
                                      "UTF-16 (little-endian) (FF FE): expected UTF-8 text") &&
                        !Catch::Contains("end of input"));
  r = run_ibvs("validate " + q(d.write("be.json", "\xFE\xFF" + utf16(kGood, false))));
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::Contains("byte order mark of UTF-16 (big-endian) (FE FF)"));
  r = run_ibvs("validate " + q(d.write("32.json", std::string("\xFF\xFE\0\0", 4) + "{")));
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::Contains("byte order mark of UTF-32 (little-endian) (FF FE 00 00)"));
  // Without a mark: the first NUL is the second byte (little-endian) or the first (big-endian).
  r = run_ibvs("validate " + q(d.write("le-nobom.json", utf16(kGood, true))));
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::StartsWith((d / "le-nobom.json").string() +
                                      ": a NUL byte at line 1, column 2: the file is not UTF-8 text (UTF-16?)"));
  r = run_ibvs("validate " + q(d.write("be-nobom.json", utf16(kGood, false))));
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::Contains(": a NUL byte at line 1, column 1: the file is not UTF-8 text (UTF-16?)"));
  // One NUL in UTF-8 text, on the third line.
  std::string text = kGood;
  const std::size_t at = text.find("\"points\"");
  text.insert(at, 1, '\0');
  r = run_ibvs("validate " + q(d.write("nul.json", text)));
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::Contains("a NUL byte at " + where(text, std::string(1, '\0')) +
                                    ": the file is not UTF-8 text (binary data?)"));
  // A UTF-8 byte order mark: the config is valid.
  r = run_ibvs("validate " + q(d.write("bom.json", "\xEF\xBB\xBF" + kGood)));
  INFO(r.out);
  CHECK(r.status == 0);
}

TEST_CASE("hostile input: NaN and Infinity are named with their key path", "[cli][hostile]") {
  TempDir d;
  for (const std::string literal : {"NaN", "Infinity", "-Infinity", "nan", "inf"}) {
    std::string text = kGood;
    text.replace(text.find("0.5, \"dt\""), 3, literal);
    const std::string cfg = d.write("c.json", text);
    const RunResult r = run_ibvs("run " + q(cfg) + " --out " + q(d / "o"));
    refused(r, d / "o");
    CHECK_THAT(r.out, Catch::StartsWith(cfg + ": /control/gain: " + where(text, literal) + ": " + literal +
                                        " is not JSON; write a number"));
  }
  // In an array, the element's index.
  std::string text = kGood;
  text.replace(text.find("[0.1, 0.1, 0]"), 13, "[0.1, NaN, 0]");
  const RunResult r = run_ibvs("validate " + q(d.write("p.json", text)));
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::Contains(": /points/2/1: " + where(text, "NaN") + ": NaN is not JSON"));
  // Other syntax errors give their key path too.
  text = kGood;
  text.replace(text.find("\"dt\""), 4, "dt");
  const RunResult s = run_ibvs("validate " + q(d.write("s.json", text)));
  refused(s, d / "o");
  CHECK_THAT(s.out, Catch::Contains(": /control: " + where(text, "dt: 0.04") + ": malformed JSON"));
}

TEST_CASE("hostile input: keys and values of 100 KB are echoed cut to about 80 bytes", "[cli][hostile]") {
  TempDir d;
  const std::string key(100000, 'k');
  std::string text = kGood;
  text.insert(text.find("\"fx\""), "\"" + key + "\": 1, ");                 // unknown key in /camera
  text.replace(text.find("\"true\""), 6, "\"" + key + "\"");                // unknown estimator
  text.insert(text.size() - 1, ", \"" + key + "\": 1, \"" + key + "\": 2");  // a duplicate
  const std::string cfg = d.write("c.json", text);
  RunResult r = run_ibvs("validate " + q(cfg));
  refused(r, d / "o");
  // The duplicate: its path and the key, each cut at 80 bytes; both on line 8.
  const std::string shown = std::string(80, 'k') + "\u2026";
  CHECK_THAT(r.out, Catch::StartsWith(cfg + ": /" + shown + ": duplicate key \"" + shown + "\" at line 8, column"));
  CHECK(r.out.find(std::string(81, 'k')) == std::string::npos);
  CHECK(r.out.size() < 1000);
  // Without the duplicate: the unknown key and the unknown estimator.
  text.erase(text.rfind(", \"" + key + "\": 2"), key.size() + 7);
  r = run_ibvs("validate " + q(d.write("c2.json", text)));
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::Contains(": /camera/" + shown + ": unknown key\n") &&
                        Catch::Contains(": /estimator/type: unknown estimator \"" + shown + "\"; expected one of") &&
                        Catch::Contains(": /" + shown + ": unknown key"));
  CHECK(r.out.find(std::string(81, 'k')) == std::string::npos);
  CHECK(r.out.size() < 2000);
  // A key holding a terminal escape sequence is shown escaped.
  r = run_ibvs("validate " + q(d.write("esc.json", R"({"\u001b[2Jx": 1})")));
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::Contains(": /\\x1b[2Jx: unknown key") && !Catch::Contains("\x1b"));
}

TEST_CASE("hostile input: --set and --vary values obey the same limits", "[cli][hostile]") {
  TempDir d;
  const std::string cfg = d.write("c.json", kGood);
  // NaN is no JSON: it is the string "NaN", which a number refuses.
  RunResult r = run_ibvs("run " + q(cfg) + " --set control.gain=NaN --out " + q(d / "o"));
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::StartsWith(cfg + ": /control/gain: expected a number, found \"NaN\""));
  // The largest value a command line holds (an argument is at most 128 KiB on Linux).
  const std::string objects = "[" + empty_objects(40000) + "]";
  r = run_bounded("validate " + q(cfg) + " --set " + q("name=" + objects), 60);
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::StartsWith(cfg + ": /name: expected a string, found an array of 40000"));
  r = run_bounded("sweep " + q(cfg) + " --vary " + q("name=" + objects) + " --out " + q(d / "o"), 60);
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::Contains("/name: sweep cell 0") && Catch::Contains("found an array of 40000"));
  // A duplicate key and a number beyond a double inside VALUE.
  r = run_ibvs("validate " + q(cfg) + " --set " + q(R"(estimator={"type": "true", "type": "gpf"})"));
  refused(r, d / "o");
  CHECK_THAT(r.out, Catch::Contains("/estimator: --set estimator={\"type\": \"true\", \"type\": \"gpf\"}: duplicate "
                                    "key \"type\" in VALUE (at /type)"));
}

TEST_CASE("hostile input: a quaternion of 1e308 is the rotation it spells, not the identity", "[cli][hostile]") {
  // Points in the object's x-z plane: turned 90 degrees about x they face the
  // camera, X_c = (x, -z, 0) + t. The identity (the overflowed normalization)
  // would show them edge-on, all at v = cy.
  const std::string base = R"({"name": "q",
  "camera": {"fx": 800, "fy": 800, "cx": 320, "cy": 240, "width": 640, "height": 480},
  "points": [[-0.1, 0, -0.1], [0.1, 0, -0.1], [0.1, 0, 0.1], [-0.1, 0, 0.1]],
  "initial_pose": {"translation": [0, 0, 1], "quaternion": QUATERNION},
  "desired_pose": {"translation": [0, 0, 0.8], "thetau_deg": [90, 0, 0]},
  "control": {"gain": 0.5, "dt": 0.04, "max_iterations": 3},
  "estimator": {"type": "true"}
})";
  TempDir d;
  auto trace = [&](const std::string& quaternion) {
    std::string text = base;
    text.replace(text.find("QUATERNION"), 10, quaternion);
    const fs::path out = d / ("o" + std::to_string(quaternion.size()));
    const RunResult r = run_ibvs("run -q " + q(d.write("c.json", text)) + " --out " + q(out));
    INFO(r.out);
    REQUIRE(r.status == 0);
    return read_file(out / "trace.csv");
  };
  const std::string huge = trace("[1e308, 1e308, 0, 0]");
  CHECK(huge == trace("[1, 1, 0, 0]"));  // the same rotation, the same arithmetic
  const std::vector<std::vector<std::string>> rows = parse_csv(huge);
  REQUIRE(rows.size() >= 2);
  auto field = [&](const std::string& name) {
    for (std::size_t c = 0; c < rows[0].size(); ++c)
      if (rows[0][c] == name) return std::stod(rows[1][c]);
    FAIL("no column " << name);
    return 0.0;
  };
  // Rx(90 deg) = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]: theta-u (pi/2, 0, 0), and
  // point i at (x_i, -z_i, 1) in the camera: depth 1, pixel (320 + 800 x, 240 - 800 z).
  CHECK(field("tux") == Approx(M_PI / 2).margin(1e-9));
  CHECK(field("tuy") == Approx(0).margin(1e-9));
  CHECK(field("tuz") == Approx(0).margin(1e-9));
  const double x[] = {-0.1, 0.1, 0.1, -0.1}, z[] = {-0.1, -0.1, 0.1, 0.1};
  for (int i = 0; i < 4; ++i) {
    INFO("point " << i);
    CHECK(field("z_" + std::to_string(i)) == Approx(1.0).margin(1e-9));
    CHECK(field("u_" + std::to_string(i)) == Approx(320 + 800 * x[i]).margin(1e-6));
    CHECK(field("v_" + std::to_string(i)) == Approx(240 - 800 * z[i]).margin(1e-6));
  }
}
