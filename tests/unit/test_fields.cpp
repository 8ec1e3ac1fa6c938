// config::Fields: a key's table entry and its binding to a struct in one line.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>

#include "ibvs/config/fields.hpp"
#include "ibvs/estimation/registry.hpp"
#include "ibvs/scenario/blocks.hpp"
#include "ibvs/scenario/config.hpp"

using nlohmann::json;
namespace cfg = ibvs::config;

namespace {

enum class Mode { slow, fast };
struct Inner {
  double rate = -1;
};
struct Toy {
  double gain = 0;
  int count = 0;
  bool on = false;
  Mode mode = Mode::slow;
  double angle = 0;  // rad, given in degrees
  Inner inner;
  double optional = -1;  // "null" default: untouched when absent
  std::string label;
};

const cfg::Fields<Toy>& toy_fields() {
  using F = cfg::Fields<Toy>;
  static const F f{
      F::number("gain", &Toy::gain, "0.5", "a gain", cfg::above(0)),
      F::integer("count", &Toy::count, "3", "a count", cfg::within(1, 10)),
      F::boolean("on", &Toy::on, "true", "a switch"),
      F::choice("mode", &Toy::mode, "\"fast\"", "a mode", {{"slow", Mode::slow}, {"fast", Mode::fast}}),
      F::number("angle_deg", &Toy::angle, "90", "an angle, deg", {}, M_PI / 180),
      F::number("rate", cfg::via(&Toy::inner, &Inner::rate), "2", "a nested member"),
      F::number("optional", &Toy::optional, "null", "optional"),
      F::text("label", &Toy::label, "\"x\"", "a label"),
      F::other("custom", cfg::Kind::array, "null", "read by hand"),
  };
  return f;
}

Toy read(const json& j, cfg::Diagnostics& d) {
  Toy t;
  cfg::ObjectReader r(&j, "/toy", toy_fields().table(), d);
  toy_fields().read(r, t);
  r.check_unknown();
  return t;
}

}  // namespace

TEST_CASE("Fields: defaults from the table land in their members", "[config][fields]") {
  cfg::Diagnostics d;
  const Toy t = read(json::object(), d);
  CHECK(d.empty());
  CHECK(t.gain == 0.5);
  CHECK(t.count == 3);
  CHECK(t.on);
  CHECK(t.mode == Mode::fast);
  CHECK(t.angle == Approx(M_PI / 2).epsilon(1e-15));
  CHECK(t.inner.rate == 2);
  CHECK(t.optional == -1);  // null default: the member keeps its own
  CHECK(t.label == "x");
}

TEST_CASE("Fields: given values land in their members, scaled", "[config][fields]") {
  cfg::Diagnostics d;
  const Toy t = read(json::parse(R"({"gain": 2, "count": 7, "on": false, "mode": "slow", "angle_deg": 180,
                                     "rate": 5, "optional": 0.25, "label": "y", "custom": [1]})"),
                     d);
  CHECK(d.empty());
  CHECK(t.gain == 2);
  CHECK(t.count == 7);
  CHECK_FALSE(t.on);
  CHECK(t.mode == Mode::slow);
  CHECK(t.angle == Approx(M_PI).epsilon(1e-15));
  CHECK(t.inner.rate == 5);
  CHECK(t.optional == 0.25);
  CHECK(t.label == "y");
}

TEST_CASE("Fields: an explicit null of a null-default key leaves the member", "[config][fields]") {
  cfg::Diagnostics d;
  const Toy t = read(json::parse(R"({"optional": null})"), d);
  CHECK(d.empty());
  CHECK(t.optional == -1);
}

TEST_CASE("Fields: the table carries kinds, ranges and the choices of a choice", "[config][fields]") {
  const cfg::KeyTable k = toy_fields().table();
  REQUIRE(k.size() == 9);
  CHECK(k[0].kind == cfg::Kind::number);
  CHECK(k[0].lo == 0);
  CHECK(k[0].lo_open);
  CHECK(k[1].kind == cfg::Kind::integer);
  CHECK(k[1].hi == 10);
  CHECK(k[3].choices == std::vector<std::string>{"slow", "fast"});
  CHECK(k[8].kind == cfg::Kind::array);
  CHECK(cfg::describe_range(k[0]) == "must be > 0");
}

TEST_CASE("Fields: bad values are reported at their key path and the default is used", "[config][fields]") {
  cfg::Diagnostics d;
  const Toy t = read(json::parse(R"({"gain": -1, "count": 11, "mode": "fats", "tpyo": 1})"), d);
  std::set<std::string> paths;
  for (const auto& i : d.items()) paths.insert(i.path);
  CHECK(paths == std::set<std::string>{"/toy/gain", "/toy/count", "/toy/mode", "/toy/tpyo"});
  CHECK(t.gain == 0.5);
  CHECK(t.count == 3);
  CHECK(t.mode == Mode::fast);
}

TEST_CASE("Fields: every core block and estimator lists each key once", "[config][fields]") {
  auto unique = [](cfg::KeyTable t, const std::string& where) {
    std::set<std::string> names;
    for (const auto& k : t) {
      INFO(where << ": " << k.name);
      CHECK(names.insert(k.name).second);
      CHECK_FALSE(k.help.empty());
    }
  };
  for (const auto& b : cfg::core_blocks()) unique(b.keys, b.path);
  for (const ibvs::EstimatorInfo* e : ibvs::all_estimators()) unique(e->keys(), std::string(e->name));
}

TEST_CASE("Fields: the control block's bindings reach Config, degrees converted", "[config][fields]") {
  // Each bound key of /control set to a value other than its default must change that member.
  const json j = json::parse(R"({
    "camera": {"fx": 800, "fy": 810, "cx": 320, "cy": 240, "width": 640, "height": 480},
    "points": [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]],
    "initial_pose": {"translation": [0, 0, 1.5], "thetau_deg": [0, 0, 10]},
    "desired_pose": {"translation": [0, 0, 1], "thetau_deg": [0, 0, 0]},
    "control": {"gain": 0.7, "dt": 0.02, "interaction": "mean", "max_iterations": 77, "tolerance": 1e-4,
                "max_translation_velocity": 0.3, "max_rotation_velocity_deg": 45, "divergence_factor": 9,
                "law": "large_projection"},
    "noise": {"pixel_sigma": 0.5, "outlier_probability": 0.01},
    "seed": 42, "name": "bound"
  })");
  const ibvs::Config c = cfg::parse(j, "c.json");
  CHECK(c.camera.fx == 800);
  CHECK(c.camera.fy == 810);
  CHECK(c.control.gain == 0.7);
  CHECK(c.control.dt == 0.02);
  CHECK(c.control.interaction == ibvs::Interaction::mean);
  CHECK(c.max_iterations == 77);
  CHECK(c.tolerance == 1e-4);
  CHECK(c.control.max_translation_velocity == 0.3);
  CHECK(c.control.max_rotation_velocity == Approx(M_PI / 4).epsilon(1e-15));
  CHECK(c.divergence_factor == 9);
  CHECK(c.control.law == ibvs::ControlLaw::large_projection);
  CHECK(c.noise.pixel_sigma == 0.5);
  CHECK(c.noise.outlier_probability == 0.01);
  CHECK(c.seed == 42);
  CHECK(c.name == "bound");
}
