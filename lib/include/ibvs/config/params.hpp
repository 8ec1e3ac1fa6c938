#pragma once
// The config blocks of a Monte Carlo study: what is drawn per trial
// (/monte_carlo), where the object points come from (/points as a
// generator) and which keys a sweep varies (/sweep). Plain data, read by
// config::parse through the key tables below.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ibvs/config/diagnostics.hpp"
#include "ibvs/config/keys.hpp"
#include "ibvs/types.hpp"

namespace ibvs::experiment {

/// /monte_carlo: per-trial perturbations (sigmas of zero-mean Gaussians).
struct MonteCarloParams {
  bool present = false;  // the block was given
  std::uint64_t trials = 100;
  double initial_translation_sigma = 0;  // m, per axis of t of the initial cMo
  double initial_rotation_sigma = 0;     // rad, per component of a theta-u turn of the initial cMo
  double desired_translation_sigma = 0;  // m, the same for cdMo
  double desired_rotation_sigma = 0;     // rad
  double point_sigma = 0;                // m, per coordinate of each object point
  double image_margin_px = 0;            // a possible start keeps every point this far inside the image
  int max_redraws = 1000;                // impossible starts tolerated before the trial is an error
  double calibration_focal_sigma = 0;     // relative, per focal length of the believed camera
  double calibration_center_sigma = 0;    // px, per coordinate of the believed principal point
  int measurement_delay_max = 0;          // frames: drawn uniformly from control.measurement_delay up to this
  int command_delay_max = 0;              // frames: the same for control.command_delay
  double quantization_px_max = 0;         // px: drawn uniformly from noise.quantization_px up to this
  double loss_probability_max = 0;        // drawn uniformly from occlusion.loss_probability up to this
  double kud_sigma = 0;                   // std. dev. of the lens's kud about camera.kud, drawn per trial
  double hand_eye_translation_sigma = 0;  // m, per axis of the hand-eye offset, drawn per trial
  double hand_eye_rotation_sigma = 0;     // rad, per theta-u component of the hand-eye turn
  bool draws_delays() const { return measurement_delay_max > 0 || command_delay_max > 0; }
};

/// /points given as an object: a planar grid or a random cloud in a box.
struct PointGenerator {
  enum class Kind { none, grid, cloud };
  Kind kind = Kind::none;
  int rows = 0, cols = 0;  // grid, in the object plane Z = 0
  double spacing = 0;      // grid pitch, m
  int count = 0;           // cloud
  Vec3 size = Vec3::Zero();    // cloud box edge lengths, m
  Vec3 center = Vec3::Zero();  // centre of the grid or the box, object frame
  bool resample = true;        // cloud: each trial draws its own cloud
};

/// One varied key of a sweep and its values, in the order given.
struct SweepAxis {
  std::string key;  // --set style path, e.g. "noise.pixel_sigma"
  std::vector<nlohmann::json> values;
};

/// /sweep: the Cartesian product of its axes (the first axis varies slowest).
struct SweepParams {
  std::vector<SweepAxis> axes;
};

config::KeyTable monte_carlo_keys();
config::KeyTable grid_keys();
config::KeyTable cloud_keys();
config::KeyTable sweep_keys();
config::KeyTable sweep_axis_keys();

/// Reads /monte_carlo (j may be null: the defaults, present = false).
MonteCarloParams read_monte_carlo(const nlohmann::json* j, config::Diagnostics& d);
/// Reads /points given as an object into g and returns the nominal points
/// (a cloud's nominal draw comes from the stream (seed, kNominalStream)).
Points3 read_point_generator(const nlohmann::json& j, std::uint64_t seed, PointGenerator& g,
                             config::Diagnostics& d);
/// Reads /sweep (j may be null: no axes).
SweepParams read_sweep(const nlohmann::json* j, config::Diagnostics& d);

}  // namespace ibvs::experiment
