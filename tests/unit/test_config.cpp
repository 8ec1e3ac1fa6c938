// Config parsing and validation: every bad-input class names its key path.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "ibvs/scenario/config.hpp"
#include "ibvs/config/diagnostics.hpp"
#include "ibvs/config/reader.hpp"
#include "ibvs/geometry/rotation.hpp"
#include "support/cli.hpp"

using ibvs::Config;
using ibvs::config::ConfigError;
using nlohmann::json;

namespace {

json good() {
  return json::parse(R"({
    "name": "t",
    "camera": {"fx": 1000, "fy": 1000, "cx": 320, "cy": 240, "width": 640, "height": 480},
    "points": [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]],
    "initial_pose": {"translation": [0.1, 0.2, 2.0], "thetau_deg": [10, 20, 30]},
    "desired_pose": {"translation": [0.0, 0.0, 1.0], "thetau_deg": [0, 0, 0]},
    "control": {"gain": 0.5, "dt": 0.04, "interaction": "current", "max_iterations": 1000, "tolerance": 1e-5},
    "estimator": {"type": "true"},
    "noise": {"pixel_sigma": 0.0},
    "seed": 1
  })");
}

/// The problems reported for j, as "path: message" lines.
std::vector<ibvs::config::Diagnostic> problems(const json& j) {
  try {
    ibvs::config::parse(j, "c.json");
  } catch (const ConfigError& e) {
    return e.items();
  }
  return {};
}

bool reports(const json& j, const std::string& path, const std::string& fragment) {
  for (const auto& d : problems(j))
    if (d.path == path && d.message.find(fragment) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST_CASE("a good config parses into the spec's quantities", "[config]") {
  const Config c = ibvs::config::parse(good(), "c.json");
  CHECK(c.camera.fx == 1000);
  CHECK(c.points.cols() == 4);
  CHECK(c.cMo.translation().isApprox(ibvs::Vec3(0.1, 0.2, 2.0)));
  const ibvs::Vec3 tu = c.cMo.thetau() * 180.0 / M_PI;
  CHECK(tu.isApprox(ibvs::Vec3(10, 20, 30), 1e-12));
  CHECK(c.control.gain == 0.5);
  CHECK(c.max_iterations == 1000);
  CHECK(c.estimator_type == "true");
  CHECK(c.make_estimator);
}

TEST_CASE("defaults fill optional blocks", "[config]") {
  json j = good();
  j.erase("control");
  j.erase("noise");
  j.erase("estimator");
  j.erase("seed");
  const Config c = ibvs::config::parse(j, "c.json");
  CHECK(c.control.gain == 0.5);
  CHECK(c.control.dt == 0.04);
  CHECK(c.tolerance == 1e-5);
  CHECK(c.estimator_type == "true");
  CHECK(c.seed == 1);
}

TEST_CASE("missing keys are named", "[config]") {
  json j = good();
  j.erase("camera");
  CHECK(reports(j, "/camera", "missing required key"));
  j = good();
  j["camera"].erase("fx");
  CHECK(reports(j, "/camera/fx", "missing required key"));
  j = good();
  j["initial_pose"].erase("translation");
  CHECK(reports(j, "/initial_pose/translation", "missing required key"));
}

TEST_CASE("unknown keys suggest the nearest known one", "[config]") {
  json j = good();
  j["control"]["tolrance"] = 1e-3;
  CHECK(reports(j, "/control/tolrance", "did you mean \"tolerance\""));
  j = good();
  j["camra"] = json::object();
  CHECK(reports(j, "/camra", "did you mean \"camera\""));
  j = good();
  j["zzzzzzzz"] = 1;
  CHECK(reports(j, "/zzzzzzzz", "unknown key"));
}

TEST_CASE("$schema and $comment are accepted in every object and other $ keys are not", "[config]") {
  json j = good();
  j["$schema"] = "../share/schema/config.schema.json";
  j["$comment"] = "what an editor or jq may want to keep";
  for (const char* block : {"camera", "control", "initial_pose", "desired_pose"}) j[block]["$comment"] = block;
  j["estimator"] = {{"type", "ekf"}, {"$comment", "a filter"}};
  j["control"]["large_projection"] = {{"$comment", "the switch"}};
  CHECK(problems(j).empty());
  const ibvs::Config c = ibvs::config::parse(j, "c.json");
  CHECK(c.estimator_type == "ekf");  // the annotations change nothing else
  j["control"]["$note"] = 1;
  CHECK(reports(j, "/control/$note", "unknown key"));
}

TEST_CASE("wrong types say what was expected and found", "[config]") {
  json j = good();
  j["camera"]["fx"] = "abc";
  CHECK(reports(j, "/camera/fx", "expected a number, found \"abc\""));
  j = good();
  j["control"]["max_iterations"] = 10.5;
  CHECK(reports(j, "/control/max_iterations", "expected an integer"));
  j = good();
  j["control"]["interaction"] = "curent";
  CHECK(reports(j, "/control/interaction", "did you mean \"current\""));
  j = good();
  j["initial_pose"]["translation"] = json::array({1, 2});
  CHECK(reports(j, "/initial_pose/translation", "expected an array of 3 numbers"));
  j = good();
  j["camera"] = 5;
  CHECK(reports(j, "/camera", "expected an object"));
}

TEST_CASE("out-of-range values are errors", "[config]") {
  json j = good();
  j["camera"]["fx"] = 0;
  CHECK(reports(j, "/camera/fx", "must be > 0"));
  j = good();
  j["control"]["dt"] = -0.1;
  CHECK(reports(j, "/control/dt", "must be > 0"));
  j = good();
  j["points"] = json::array({json::array({0, 0, 0}), json::array({1, 0, 0})});
  CHECK(reports(j, "/points", "at least 3 points"));
  j = good();
  j["noise"]["outlier_probability"] = 1.5;
  CHECK(reports(j, "/noise/outlier_probability", "must be in [0, 1]"));
  j = good();
  j["points"][1][2] = "x";
  CHECK(reports(j, "/points/1/2", "expected a finite number"));
}

TEST_CASE("poses are checked against the camera", "[config]") {
  json j = good();
  j["initial_pose"]["translation"] = json::array({0, 0, -1});
  CHECK(reports(j, "/initial_pose", "behind the camera"));
  j = good();
  j["desired_pose"]["translation"] = json::array({2.0, 0, 1});  // x = 2: far outside 640 px
  CHECK(reports(j, "/desired_pose", "outside the 640x480 image"));
}

TEST_CASE("rotation keys: exactly one, quaternion non-zero", "[config]") {
  json j = good();
  j["initial_pose"]["rpy_deg"] = json::array({0, 0, 0});
  CHECK(reports(j, "/initial_pose", "exactly one of"));
  j = good();
  j["initial_pose"].erase("thetau_deg");
  CHECK(reports(j, "/initial_pose", "missing rotation"));
  j = good();
  j["initial_pose"].erase("thetau_deg");
  j["initial_pose"]["quaternion"] = json::array({0, 0, 0, 0});
  CHECK(reports(j, "/initial_pose/quaternion", "non-zero"));
}

TEST_CASE("a quaternion is normalized on read and rpy follows Rz Ry Rx", "[config]") {
  json j = good();
  j["initial_pose"].erase("thetau_deg");
  j["initial_pose"]["quaternion"] = json::array({2.0, 0, 0, 0});  // identity, not unit
  CHECK(ibvs::config::parse(j, "c.json").cMo.rotation().isApprox(ibvs::Mat3::Identity(), 1e-15));
  j = good();
  j["initial_pose"].erase("thetau_deg");
  j["initial_pose"]["rpy_deg"] = json::array({0, 0, 90});  // yaw 90: x -> y
  const ibvs::Mat3 R = ibvs::config::parse(j, "c.json").cMo.rotation();
  CHECK((R * ibvs::Vec3::UnitX()).isApprox(ibvs::Vec3::UnitY(), 1e-12));
}

TEST_CASE("unknown estimators are named with a suggestion", "[config]") {
  json j = good();
  j["estimator"]["type"] = "noisey";
  CHECK(reports(j, "/estimator/type", "did you mean \"noisy\""));
  j = good();
  j["estimator"] = {{"type", "constant"}};
  CHECK(reports(j, "/estimator/depth", "missing required key"));
  j = good();
  j["estimator"] = {{"type", "constant"}, {"depth", -1}};
  CHECK(reports(j, "/estimator/depth", "must be > 0"));
  j = good();
  j["estimator"] = {{"type", "noisy"}, {"relative_error", 0.1}, {"mode", "gauss"}};
  CHECK(reports(j, "/estimator/mode", "one of \"bias\", \"random\""));
  j = good();
  j["estimator"] = {{"type", "true"}, {"depth", 1}};
  CHECK(reports(j, "/estimator/depth", "unknown key"));
}

TEST_CASE("every problem is reported, not just the first", "[config]") {
  json j = good();
  j["camera"]["fx"] = -1;
  j["control"]["dt"] = 0;
  j["control"]["gian"] = 1;
  j["noise"]["pixel_sigma"] = -2;
  const auto p = problems(j);
  std::vector<std::string> paths;
  for (const auto& d : p) paths.push_back(d.path);
  for (const char* want : {"/camera/fx", "/control/dt", "/control/gian", "/noise/pixel_sigma"})
    CHECK(std::find(paths.begin(), paths.end(), want) != paths.end());
}

TEST_CASE("overrides with --set: JSON values, strings, nested paths, arrays", "[config]") {
  json j = good();
  ibvs::config::apply_override(j, "control.gain=0.8", "c.json");
  CHECK(j["control"]["gain"] == 0.8);
  ibvs::config::apply_override(j, "estimator.type=constant", "c.json");  // not JSON: a string
  CHECK(j["estimator"]["type"] == "constant");
  ibvs::config::apply_override(j, "estimator.depth=1.5", "c.json");
  CHECK(ibvs::config::parse(j, "c.json").estimator_type == "constant");
  ibvs::config::apply_override(j, "points.0.2=0.05", "c.json");
  CHECK(j["points"][0][2] == 0.05);
  ibvs::config::apply_override(j, "noise.velocity_sigma=[0.01, 0.5]", "c.json");
  CHECK(j["noise"]["velocity_sigma"][1] == 0.5);
  ibvs::config::apply_override(j, "name=\"quoted\"", "c.json");
  CHECK(j["name"] == "quoted");
  ibvs::config::apply_override(j, "new.block.key=1", "c.json");  // creates objects; parse then rejects it
  CHECK(j["new"]["block"]["key"] == 1);
  CHECK_THROWS_AS(ibvs::config::apply_override(j, "control.gain", "c.json"), ConfigError);
  CHECK_THROWS_AS(ibvs::config::apply_override(j, "=3", "c.json"), ConfigError);
  CHECK_THROWS_AS(ibvs::config::apply_override(j, "points.99.0=1", "c.json"), ConfigError);
  CHECK_THROWS_AS(ibvs::config::apply_override(j, "points.x=1", "c.json"), ConfigError);
  CHECK_THROWS_AS(ibvs::config::apply_override(j, "control.gain.x=1", "c.json"), ConfigError);
  CHECK_THROWS_AS(ibvs::config::apply_override(j, "a..b=1", "c.json"), ConfigError);
}

TEST_CASE("a huge number from --set is an error naming it, not a crash", "[config]") {
  json j = good();
  try {
    ibvs::config::apply_override(j, "camera.fx=1e999", "c.json");
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK_THAT(e.what(), Catch::Contains("--set camera.fx=1e999: number out of range"));
  }
  CHECK(j["camera"]["fx"] == 1000);  // unchanged
}

TEST_CASE("malformed JSON gives line and column", "[config]") {
  ibvs::test::TempDir dir;
  const std::string path = dir.write("bad.json", "{\n  \"name\": \"x\",\n  \"camera\": {,}\n}\n");
  try {
    ibvs::config::read_json(path);
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK_THAT(e.what(), Catch::Contains("line 3, column") && Catch::Contains("malformed JSON"));
    CHECK_THAT(e.what(), Catch::StartsWith(path));
  }
  CHECK_THROWS_AS(ibvs::config::read_json((dir / "missing.json").string()), ConfigError);
  const std::string big = dir.write("big.json", "{\"seed\": 1e999}");
  CHECK_THROWS_AS(ibvs::config::read_json(big), ConfigError);
}

TEST_CASE("edit distance and suggestions", "[config]") {
  CHECK(ibvs::config::edit_distance("kitten", "sitting") == 3);
  CHECK(ibvs::config::edit_distance("", "abc") == 3);
  CHECK(ibvs::config::nearest("tolrance", {"gain", "tolerance", "dt"}) == "tolerance");
  CHECK(ibvs::config::nearest("qqqqqq", {"gain", "tolerance", "dt"}).empty());
}

TEST_CASE("every shipped config validates", "[config]") {
  for (const auto& e : std::filesystem::recursive_directory_iterator(ibvs::test::source_path("configs"))) {
    if (e.path().extension() != ".json") continue;
    INFO(e.path().string());
    CHECK_NOTHROW(ibvs::config::load(e.path().string()));
  }
}

TEST_CASE("overriding estimator.type=true selects the estimator named true", "[config]") {
  json j = good();
  j["estimator"]["type"] = "constant";
  ibvs::config::apply_override(j, "estimator.type=true", "c.json");  // JSON true, not "true"
  CHECK(j["estimator"]["type"].is_boolean());
  CHECK(ibvs::config::parse(j, "c.json").estimator_type == "true");
  j = good();
  j["name"] = 12;
  CHECK(reports(j, "/name", "quote text"));
}

TEST_CASE("a --set value that is not UTF-8 is a config error (found by the fuzzer)", "[config]") {
  json j = good();
  CHECK_THROWS_AS(ibvs::config::apply_override(j, "name=\x81\xff", "c.json"), ConfigError);
  CHECK(ibvs::config::show(json("ok")) == "\"ok\"");
}
