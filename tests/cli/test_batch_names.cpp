// ibvs batch names each member folder after its config file, by a rule that
// does not depend on the order of the arguments.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <map>

#include "support/cli.hpp"

using namespace ibvs::test;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

/// member folder -> the config its run.json says it ran.
std::map<std::string, std::string> mapping(const fs::path& out) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::directory_iterator(out))
    m[e.path().filename().string()] = json::parse(read_file(e.path() / "run.json"))["config"].get<std::string>();
  return m;
}

}  // namespace

TEST_CASE("batch: folders are named by config file and reversing the arguments keeps the mapping", "[batch]") {
  TempDir d;
  json cfg = json::parse(read_file(source_path("configs/visp-tutorial.json")));
  cfg["control"]["max_iterations"] = 3;
  for (const char* sub : {"x/a", "x/b", "y/a"}) fs::create_directories(d / sub);
  // Three ekf.json: x/a and y/a share their nearest folder, so two parents are needed; other.json stays plain.
  const std::vector<std::string> files = {d.write("x/a/ekf.json", cfg.dump()), d.write("x/b/ekf.json", cfg.dump()),
                                          d.write("y/a/ekf.json", cfg.dump()), d.write("x/other.json", cfg.dump())};
  std::string forward, backward;
  for (const auto& f : files) forward += " " + q(f);
  for (auto it = files.rbegin(); it != files.rend(); ++it) backward += " " + q(*it);
  REQUIRE(run_ibvs("batch" + forward + " -q --out " + q(d / "f")).status == 0);
  REQUIRE(run_ibvs("batch" + backward + " -q --out " + q(d / "r")).status == 0);
  const auto f = mapping(d / "f");
  CHECK(f == mapping(d / "r"));
  const std::map<std::string, std::string> want = {
      {"x-a-ekf", files[0]}, {"x-b-ekf", files[1]}, {"y-a-ekf", files[2]}, {"other", files[3]}};
  CHECK(f == want);
}

TEST_CASE("batch: two configs of one stem in different folders get their parent folder's name", "[batch]") {
  TempDir d;
  json cfg = json::parse(read_file(source_path("configs/visp-tutorial.json")));
  cfg["control"]["max_iterations"] = 3;
  fs::create_directories(d / "a");
  fs::create_directories(d / "b");
  const std::string a = d.write("a/ekf.json", cfg.dump()), b = d.write("b/ekf.json", cfg.dump());
  REQUIRE(run_ibvs("batch " + q(b) + " " + q(a) + " -q --out " + q(d / "o")).status == 0);
  CHECK(mapping(d / "o") == std::map<std::string, std::string>{{"a-ekf", a}, {"b-ekf", b}});
  // The same file twice has no name of its own: nothing runs.
  const RunResult twice = run_ibvs("batch " + q(a) + " " + q(a) + " -q --out " + q(d / "t"));
  CHECK(twice.status == 2);
  CHECK(twice.out.find("given twice") != std::string::npos);
  CHECK(!fs::exists(d / "t"));
}
