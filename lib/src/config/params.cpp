#include "ibvs/config/params.hpp"

#include <cmath>
#include <set>

#include <fmt/format.h>

#include "ibvs/config/fields.hpp"
#include "ibvs/config/reader.hpp"
#include "ibvs/config/points.hpp"

namespace ibvs::experiment {

using config::Kind;
using config::KeySpec;
using config::kInf;
using json = nlohmann::json;

namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr std::size_t kMaxCells = 100000;
}  // namespace

// Function-local tables: safe to use from other static initializers (core_blocks).
namespace {
using config::above;
using config::at_least;
using config::within;

const config::Fields<MonteCarloParams>& monte_carlo_fields() {
  using F = config::Fields<MonteCarloParams>;
  using M = MonteCarloParams;
  static const F f{
      F::integer("trials", &M::trials, "100", "Number of trials; trial k draws only from the streams of (seed, k).", within(1, 1e9)),
      F::number("initial_translation_sigma", &M::initial_translation_sigma, "0", "Std. dev. of a Gaussian offset added to each axis of the initial cMo translation, m.", at_least(0)),
      F::number("initial_rotation_sigma_deg", &M::initial_rotation_sigma, "0", "Std. dev. of each theta-u component of a random turn of the initial cMo, R <- exp(dtheta) R (about the camera axes through the object origin), deg.", at_least(0), kDeg),
      F::number("desired_translation_sigma", &M::desired_translation_sigma, "0", "As initial_translation_sigma, for the desired pose (the goal image moves with it), m.", at_least(0)),
      F::number("desired_rotation_sigma_deg", &M::desired_rotation_sigma, "0", "As initial_rotation_sigma_deg, for the desired pose, deg.", at_least(0), kDeg),
      F::number("point_sigma", &M::point_sigma, "0", "Std. dev. of Gaussian noise on each coordinate of each object point, drawn per trial, m; the desired image is that of the perturbed object.", at_least(0)),
      F::number("image_margin_px", &M::image_margin_px, "0", "A start is possible only when every point projects at least this far inside the image at both poses, px.", at_least(0)),
      F::integer("max_redraws", &M::max_redraws, "1000", "Impossible starts redrawn (from the same stream) before the trial is given up with status error.", within(0, 1e6)),
      F::number("calibration_focal_sigma", &M::calibration_focal_sigma, "0", "Std. dev. sigma of the error of each focal length of the camera the controller and the estimators believe, drawn per trial on top of /calibration_error as f exp(sigma n) (0.05: about 5 %).", within(0, 0.5)),
      F::number("calibration_center_sigma_px", &M::calibration_center_sigma, "0", "Std. dev. of the error of each coordinate of the believed principal point, drawn per trial, px.", at_least(0)),
      F::integer("measurement_delay_max", &M::measurement_delay_max, "0", "When above control.measurement_delay, each trial draws its measurement delay uniformly from control.measurement_delay to this, frames (0: not drawn).", within(0, 1000)),
      F::integer("command_delay_max", &M::command_delay_max, "0", "When above control.command_delay, each trial draws its command delay uniformly from control.command_delay to this, frames (0: not drawn).", within(0, 1000)),
      F::number("quantization_px_max", &M::quantization_px_max, "0", "When above noise.quantization_px, each trial draws its detector resolution uniformly between noise.quantization_px and this, px (0: not drawn).", within(0, 1000)),
      F::number("loss_probability_max", &M::loss_probability_max, "0", "When above occlusion.loss_probability, each trial draws its per-frame loss probability uniformly between occlusion.loss_probability and this (0: not drawn; Cartesian points only, as /occlusion).", within(0, 1)),
      F::number("hand_eye_translation_sigma", &M::hand_eye_translation_sigma, "0", "Std. dev. of each axis of a translation drawn per trial onto /hand_eye_error (identity when absent), m.", at_least(0)),
      F::number("hand_eye_rotation_sigma_deg", &M::hand_eye_rotation_sigma, "0", "Std. dev. of each theta-u component of a turn drawn per trial onto /hand_eye_error, R <- exp(dtheta) R, deg.", at_least(0), kDeg),
      F::number("kud_sigma", &M::kud_sigma, "0", "Std. dev. of the lens's radial distortion, drawn per trial as camera.kud + kud_sigma n (camera.kdu, the model the controller reads pixels back with, stays as set).", within(0, 10)),
  };
  return f;
}

const config::Fields<PointGenerator>& grid_fields() {
  using F = config::Fields<PointGenerator>;
  using G = PointGenerator;
  static const F f{
      F::choice("generator", &G::kind, "", "\"grid\": rows x cols points in the object plane Z = center.z.",
                {{"grid", G::Kind::grid}, {"cloud", G::Kind::cloud}}),
      F::integer("rows", &G::rows, "", "Rows of the grid (along y).", within(1, 1000)),
      F::integer("cols", &G::cols, "", "Columns of the grid (along x).", within(1, 1000)),
      F::number("spacing", &G::spacing, "", "Distance between neighbouring points, m.", above(0)),
      F::vec3("center", &G::center, "[0, 0, 0]", "Centre of the grid in the object frame, m."),
  };
  return f;
}

const config::Fields<PointGenerator>& cloud_fields() {
  using F = config::Fields<PointGenerator>;
  using G = PointGenerator;
  static const F f{
      F::choice("generator", &G::kind, "", "\"cloud\": points uniform in a box.",
                {{"grid", G::Kind::grid}, {"cloud", G::Kind::cloud}}),
      F::integer("count", &G::count, "", "Number of points.", within(3, 100000)),
      F::vec3("size", &G::size, "", "Edge lengths of the box [X, Y, Z], m (0 along Z gives a planar cloud)."),
      F::vec3("center", &G::center, "[0, 0, 0]", "Centre of the box in the object frame, m."),
      F::boolean("resample", &G::resample, "true", "Each Monte Carlo trial draws its own cloud; false: one cloud, drawn from the stream (seed, 2^64-1), for all."),
  };
  return f;
}
}  // namespace

config::KeyTable monte_carlo_keys() { return monte_carlo_fields().table(); }
config::KeyTable grid_keys() { return grid_fields().table(); }
config::KeyTable cloud_keys() { return cloud_fields().table(); }

config::KeyTable sweep_keys() {
  static const std::vector<KeySpec> k = {
      {"vary", Kind::array, "", "Axes of the grid, [{\"key\": PATH, \"values\": [...]}, ...]; the first varies slowest. --vary KEY=V1,V2 adds or replaces one."},
  };
  return k;
}

config::KeyTable sweep_axis_keys() {
  static const std::vector<KeySpec> k = {
      {"key", Kind::string, "", "The --set style path of the varied key, e.g. \"noise.pixel_sigma\" or \"estimator\"."},
      {"values", Kind::array, "", "Its values (any JSON), at least one."},
  };
  return k;
}

MonteCarloParams read_monte_carlo(const json* j, config::Diagnostics& d) {
  MonteCarloParams m;
  if (j && j->is_null()) j = nullptr;
  m.present = j != nullptr;
  json empty = json::object();
  config::ObjectReader r(j ? j : &empty, "/monte_carlo", monte_carlo_keys(), d);
  monte_carlo_fields().read(r, m);
  r.check_unknown();
  return m;
}

Points3 read_point_generator(const json& j, std::uint64_t seed, PointGenerator& g, config::Diagnostics& d) {
  g = {};
  const auto gen = j.find("generator");
  if (gen == j.end()) {
    d.error("/points/generator", "missing required key (expected \"grid\" or \"cloud\", or give /points as an array of [X, Y, Z])");
    return Points3(3, 0);
  }
  if (!gen->is_string() || (*gen != "grid" && *gen != "cloud")) {
    const std::string near = gen->is_string() ? config::nearest(gen->get<std::string>(), {"grid", "cloud"}) : "";
    d.error("/points/generator", fmt::format("expected one of \"grid\", \"cloud\", found {}{}", config::show(*gen),
                                             near.empty() ? "" : fmt::format(" (did you mean \"{}\"?)", near)));
    return Points3(3, 0);
  }
  const std::size_t before = d.items().size();
  Points3 P(3, 0);
  if (*gen == "grid") {
    config::ObjectReader r(&j, "/points", grid_keys(), d);
    g.kind = PointGenerator::Kind::grid;
    grid_fields().read(r, g);
    r.check_unknown();
    if (d.items().size() == before && g.rows * g.cols < 3)
      d.error("/points", fmt::format("a grid needs at least 3 points, found {} x {}", g.rows, g.cols));
  } else {
    config::ObjectReader r(&j, "/points", cloud_keys(), d);
    g.kind = PointGenerator::Kind::cloud;
    cloud_fields().read(r, g);
    r.check_unknown();
    if (!(g.size.minCoeff() >= 0)) d.error("/points/size", fmt::format("edge lengths must be >= 0, found [{}, {}, {}]", g.size.x(), g.size.y(), g.size.z()));
  }
  if (d.items().size() != before) {
    g = {};
    return Points3(3, 0);
  }
  Rng rng(seed, kNominalStream);
  generate_points(g, rng, P);
  return P;
}

SweepParams read_sweep(const json* j, config::Diagnostics& d) {
  SweepParams s;
  if (!j || j->is_null()) return s;
  config::ObjectReader r(j, "/sweep", sweep_keys(), d);
  if (!j->is_object()) return s;  // reported by the reader
  r.check_unknown();
  const json* vary = r.raw("vary");
  if (!vary) {
    d.error("/sweep/vary", "missing required key (expected an array of {\"key\": PATH, \"values\": [...]})");
    return s;
  }
  if (!vary->is_array()) {
    d.error("/sweep/vary", fmt::format("expected an array of {{\"key\": PATH, \"values\": [...]}}, found {}", config::show(*vary)));
    return s;
  }
  std::set<std::string> seen;
  std::size_t cells = 1;
  for (std::size_t i = 0; i < vary->size(); ++i) {
    const std::string path = fmt::format("/sweep/vary/{}", i);
    if (!(*vary)[i].is_object()) {
      d.error(path, fmt::format("expected {{\"key\": PATH, \"values\": [...]}}, found {}", config::show((*vary)[i])));
      continue;
    }
    config::ObjectReader a(&(*vary)[i], path, sweep_axis_keys(), d);
    SweepAxis axis;
    axis.key = a.string("key");
    const json* values = a.raw("values");
    a.check_unknown();
    if (!values) {
      d.error(path + "/values", "missing required key (expected an array of values)");
    } else if (!values->is_array() || values->empty()) {
      d.error(path + "/values", fmt::format("expected a non-empty array of values, found {}", config::show(*values)));
    } else {
      axis.values.assign(values->begin(), values->end());
    }
    if (!a.has("key")) continue;
    if (axis.key.empty() || axis.key.front() == '.' || axis.key.back() == '.' ||
        axis.key.find("..") != std::string::npos) {
      d.error(path + "/key", fmt::format("expected a key path such as \"noise.pixel_sigma\", found \"{}\"", config::clip(axis.key)));
    } else if (axis.key == "sweep" || axis.key.rfind("sweep.", 0) == 0) {
      d.error(path + "/key", "a sweep cannot vary its own /sweep block");
    } else if (!seen.insert(axis.key).second) {
      d.error(path + "/key", fmt::format("\"{}\" is varied twice", config::clip(axis.key)));
    }
    if (!axis.values.empty()) {
      cells *= axis.values.size();
      if (cells > kMaxCells) {
        d.error("/sweep/vary", fmt::format("the grid has more than {} cells", kMaxCells));
        return s;
      }
    }
    s.axes.push_back(std::move(axis));
  }
  return s;
}

}  // namespace ibvs::experiment
