#pragma once
// The experiment config: the JSON of spec/interface.md, parsed and checked.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string>

#include "ibvs/camera/pinhole.hpp"
#include "ibvs/config/json_text.hpp"
#include "ibvs/control/control_law.hpp"
#include "ibvs/estimation/registry.hpp"
#include "ibvs/features/registry.hpp"
#include "ibvs/config/params.hpp"
#include "ibvs/geometry/se3.hpp"
#include "ibvs/types.hpp"

namespace ibvs {

struct NoiseParams {
  double pixel_sigma = 0;          // px
  double velocity_sigma_v = 0;     // m/s, per translational component
  double velocity_sigma_w = 0;     // rad/s, per rotational component
  double outlier_probability = 0;  // per point and iteration
  double quantization_px = 0;      // measured pixels rounded to this grid (0: off)
};

/// The intrinsics the controller and the estimators believe, as errors of the
/// true camera's: fx (1 + fx_rel), fy (1 + fy_rel), cx + cx_px, cy + cy_px.
struct CalibrationError {
  double fx_rel = 0, fy_rel = 0;
  double cx_px = 0, cy_px = 0;
  Pinhole applied_to(Pinhole c) const {
    c.fx *= 1 + fx_rel, c.fy *= 1 + fy_rel, c.cx += cx_px, c.cy += cy_px;
    return c;
  }
};

/// /occlusion: points hidden for stretches. Each frame a seen point is lost
/// with loss_probability and a hidden one comes back with regain_probability
/// (a two-state Markov chain per point, from a stream of its own); a point
/// whose pixel lies in the region [u_min, v_min, u_max, v_max] is hidden too.
struct Occlusion {
  double loss_probability = 0;
  double regain_probability = 0.25;
  bool has_region = false;
  Eigen::Vector4d region = Eigen::Vector4d::Zero();
  bool drawn = false;  // monte_carlo.loss_probability_max draws the loss per trial
  bool enabled() const { return loss_probability > 0 || has_region || drawn; }
  bool in_region(const Vec2& uv) const {
    return has_region && uv.x() >= region[0] && uv.x() <= region[2] && uv.y() >= region[1] && uv.y() <= region[3];
  }
};

struct Config {
  std::string file;  // where it was read from, for messages
  std::string name;
  Pinhole camera;             // the true camera: what projects the points
  CalibrationError calibration;  // /calibration_error: the camera the controller believes
  Pinhole believed_camera;    // camera with the calibration error (the same when there is none)
  /// /hand_eye_error: cMc', the frame the twist is executed in (c) against the
  /// one the controller commands (c'); identity when absent.
  SE3 hand_eye;
  bool hand_eye_error = false;
  Points3 points;  // object frame, one per column: what the camera measures, for every family
  std::shared_ptr<const FeatureSet> features = cartesian_points();  // /features: what the servo sees
  SE3 cMo;         // initial pose
  SE3 cdMo;        // desired pose
  ControlParams control;
  int max_iterations = 1000;
  double tolerance = 1e-5;
  double divergence_factor = 100;
  NoiseParams noise;
  Occlusion occlusion;
  std::uint64_t seed = 1;
  std::string estimator_type;
  EstimatorFactory make_estimator;
  experiment::MonteCarloParams monte_carlo;  // /monte_carlo (defaults when absent)
  experiment::PointGenerator point_generator;  // /points given as a generator (kind none: a list)
  experiment::SweepParams sweep;             // /sweep (no axes when absent)
  nlohmann::json resolved;  // the JSON after --set overrides, as validated
};

namespace config {

// read_json and parse_json_text: ibvs/config/json_text.hpp.
/// Applies one "a.b.c=VALUE" override; VALUE is parsed as JSON when it parses,
/// else taken as a string (parse_json_value: the limits of JSON files apply).
/// Throws ConfigError naming --set.
void apply_override(nlohmann::json& j, std::string_view assignment, const std::string& file);
/// Parses and validates everything; throws ConfigError listing every problem found.
Config parse(const nlohmann::json& j, const std::string& file);
/// read_json + overrides + parse.
Config load(const std::string& path, std::span<const std::string> overrides = {});

}  // namespace config
}  // namespace ibvs
