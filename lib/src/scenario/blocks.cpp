#include "ibvs/scenario/blocks.hpp"

#include <cmath>
#include <vector>

namespace ibvs::config {

namespace {

KeyTable points_file_keys() {
  static const std::vector<KeySpec> k = {
      {"file", Kind::string, "",
       "A file of X Y Z lines in metres (commas or blanks, # comments, a header line allowed), relative to the "
       "config's folder; the points are copied into the resolved config."},
  };
  return k;
}

}  // namespace

namespace {
constexpr double kDeg = M_PI / 180.0;
}  // namespace

// Function-local tables: safe to use from other static initializers.

const Fields<Config>& top_fields() {
  using F = Fields<Config>;
  static const F f{
      F::text("name", &Config::name, "\"ibvs\"", "Experiment name, copied into summaries."),
      F::other("camera", Kind::object, "", "Pinhole intrinsics and image size (see /camera)."),
      F::other("points", Kind::array, "null", "Object-frame points [[X, Y, Z], ...] in metres, at least 3 (required, except for the feature families that bring their own: lines, circle); or {\"file\": \"pts.csv\"}, a file of X Y Z lines (commas or blanks, # comments, a header line allowed; relative to the config's folder); or a generator {\"generator\": \"grid\" | \"cloud\", ...} (see /points)."),
      F::other("features", Kind::object, "{\"type\": \"points\"}",
               "What the servo sees: points (the spec's x, y), polar, sphere, pbvs, 2half, moments, lines, circle (docs/features.md)."),
      F::other("initial_pose", Kind::object, "", "cMo at the start (see /initial_pose)."),
      F::other("desired_pose", Kind::object, "", "cMo at the goal; the desired image is taken there."),
      F::other("control", Kind::object, "{}", "Control law, step and stopping rules (see /control)."),
      F::other("estimator", Kind::object, "{\"type\": \"true\"}", "Depth estimator (see `ibvs estimators`)."),
      F::other("noise", Kind::object, "{}", "Measurement and actuation noise (see /noise)."),
      F::other("calibration_error", Kind::object, "null",
               "Errors of the camera the controller and the estimators believe (see /calibration_error)."),
      F::other("occlusion", Kind::object, "null",
               "Points hidden for stretches: a per-frame chance of losing and of regaining each, or an image region that hides them (see /occlusion; Cartesian points only)."),
      F::other("hand_eye_error", Kind::object, "null",
               "A pose cMc': the frame the twist moves (c) seen from the one the controller commands (c'); translation and one rotation key, as a pose (see /initial_pose)."),
      F::integer("seed", &Config::seed, "1", "Seed of every random draw; trial k uses the stream (seed, k).", within(0, 4.6e18)),
      F::other("monte_carlo", Kind::object, "null", "Per-trial perturbations of `ibvs mc` (see /monte_carlo)."),
      F::other("sweep", Kind::object, "null", "Keys `ibvs sweep` varies (see /sweep)."),
  };
  return f;
}

const Fields<Pinhole>& camera_fields() {
  using F = Fields<Pinhole>;
  static const F f{
      F::number("fx", &Pinhole::fx, "", "Focal length along x, px.", above(0)),
      F::number("fy", &Pinhole::fy, "", "Focal length along y, px.", above(0)),
      F::number("cx", &Pinhole::cx, "", "Principal point x, px."),
      F::number("cy", &Pinhole::cy, "", "Principal point y, px."),
      F::integer("width", &Pinhole::width, "", "Image width, px.", within(1, 1e6)),
      F::integer("height", &Pinhole::height, "", "Image height, px.", within(1, 1e6)),
      F::number("kud", &Pinhole::kud, "0",
                "Radial distortion of the lens (ViSP's kud): a point at normalized radius r images at the pinhole pixel of (x, y) (1 + kud r^2).",
                within(-10, 10)),
      F::number("kdu", &Pinhole::kdu, "0",
                "The distortion model the controller and the estimators read pixels with (ViSP's kdu): x = x_d (1 + kdu r_d^2) for the pinhole reading x_d; 0 reads the pixels as measured.",
                within(-10, 10)),
  };
  return f;
}

const Fields<SE3>& pose_fields() {
  using F = Fields<SE3>;
  static const F f{
      F::other("translation", Kind::vec3, "", "t of cMo, metres: the object origin in the camera frame."),
      F::other("thetau_deg", Kind::vec3, "null", "Rotation as axis*angle (ViSP's theta-u), degrees."),
      F::other("rpy_deg", Kind::vec3, "null", "Rotation as [roll, pitch, yaw], degrees; R = Rz(yaw) Ry(pitch) Rx(roll)."),
      F::other("quaternion", Kind::vec4, "null", "Rotation as [w, x, y, z]; normalized on read."),
  };
  return f;
}

const Fields<Config>& control_fields() {
  using F = Fields<Config>;
  using C = ControlParams;
  static const F f{
      F::number("gain", via(&Config::control, &C::gain), "0.5", "Constant gain lambda of v = -lambda pinv(L) e.", above(0)),
      F::number("dt", via(&Config::control, &C::dt), "0.04", "Sampling period, s: each velocity is held this long.", above(0)),
      F::choice("interaction", via(&Config::control, &C::interaction), "\"current\"",
                "Which L_hat: at the current features and estimated depths, at the desired ones, or their mean.",
                {{"current", Interaction::current}, {"desired", Interaction::desired}, {"mean", Interaction::mean}}),
      F::integer("max_iterations", &Config::max_iterations, "1000",
                 "At most this many camera motions: the last row is iteration max_iterations (ViSP's count).", within(1, 1e8)),
      F::number("tolerance", &Config::tolerance, "1e-5", "Converged when ||e|| (normalized) falls below this.", above(0)),
      F::other("adaptive_gain", Kind::object, "null", "ViSP's adaptive gain {lambda_0, lambda_inf, slope_0}; replaces gain."),
      F::number("max_translation_velocity", via(&Config::control, &C::max_translation_velocity), "0",
                "Saturation of |v|, m/s; 0 = off. Scales the whole twist.", at_least(0)),
      F::number("max_rotation_velocity_deg", via(&Config::control, &C::max_rotation_velocity), "0",
                "Saturation of |w|, deg/s; 0 = off. Scales the whole twist.", at_least(0), kDeg),
      F::number("divergence_factor", &Config::divergence_factor, "100",
                "Diverged when ||e|| exceeds this times max(||e_0||, tolerance).", above(1)),
      F::choice("law", via(&Config::control, &C::law), "\"classic\"",
                "classic: v = -lambda pinv(L) e; large_projection: servo ||e|| (Marey & Chaumette 2010), leaving a 5-D null space for active_estimation, with a smooth switch back to classic near the goal (see /control/large_projection).",
                {{"classic", ControlLaw::classic}, {"large_projection", ControlLaw::large_projection}}),
      F::other("large_projection", Kind::object, "{}", "Switch of the large projection law (see /control/large_projection)."),
      F::other("active_estimation", Kind::object, "{}", "Null-space motion that excites depth estimation; needs law large_projection (see /control/active_estimation)."),
      F::integer("measurement_delay", via(&Config::control, &C::measurement_delay), "0",
                 "Frames between an image and its use: at iteration k the controller and the estimators see the image taken at k - d; before the first one arrives the camera holds still.",
                 within(0, 1000)),
      F::integer("command_delay", via(&Config::control, &C::command_delay), "0",
                 "Frames between a twist and its execution: over [k, k + 1) the robot executes the twist computed at k - d (zero before); the estimators integrate the twists as commanded.",
                 within(0, 1000)),
  };
  return f;
}

const Fields<AdaptiveGain>& adaptive_gain_fields() {
  using F = Fields<AdaptiveGain>;
  static const F f{
      F::number("lambda_0", &AdaptiveGain::lambda_0, "", "Gain at ||pinv(L) e||_inf = 0.", above(0)),
      F::number("lambda_inf", &AdaptiveGain::lambda_inf, "", "Gain for large errors.", above(0)),
      F::number("slope_0", &AdaptiveGain::slope_0, "", "Slope of lambda at 0.", above(0)),
  };
  return f;
}

const Fields<LargeProjection>& large_projection_fields() {
  using F = Fields<LargeProjection>;
  using P = LargeProjection::Primary;
  static const F f{
      F::number("switch_high", &LargeProjection::switch_high, "0.2", "Pure norm law while ||e|| >= switch_high ||e_0||.",
                within_open(0, 1, true, false)),
      F::number("switch_low", &LargeProjection::switch_low, "0.02",
                "Pure classic law once ||e|| <= switch_low ||e_0||; a sigmoid in between.", within(0, 1)),
      F::choice("primary", &LargeProjection::primary, "\"classic\"",
                "The twist far from the goal: classic, the classic law throughout with only the null-space term added (same rate of ||e||, the classic path); norm, the norm law (Marey & Chaumette), better only where the task's own motion barely excites depth (a pure approach with the observer).",
                {{"norm", P::norm}, {"classic", P::classic}}),
  };
  return f;
}

const Fields<ActiveEstimation>& active_estimation_fields() {
  using F = Fields<ActiveEstimation>;
  using A = ActiveEstimation;
  static const F f{
      F::boolean("enabled", &A::enabled, "false", "Add the active term z in the null space of the norm task."),
      F::number("target_excitation", &A::target_excitation, "0.0025",
                "Excitation min_i |Omega_i(v)|^2 sought, m^2/s^2 (0.0025 = a 5 cm/s motion across the rays).", above(0)),
      F::number("max_speed", &A::max_speed, "0.05", "Largest translational speed of z, m/s.", above(0)),
      F::number("uncertainty_goal", &A::uncertainty_goal, "0.005",
                "z fades out as the worst relative depth uncertainty falls from 2x this to this (gpf, ekf: zstd / zhat; observer: the fraction of its error left).",
                above(0)),
  };
  return f;
}

const Fields<Occlusion>& occlusion_fields() {
  using F = Fields<Occlusion>;
  static const F f{
      F::number("loss_probability", &Occlusion::loss_probability, "0",
                "Probability that a seen point is hidden at the next frame (per point and frame).", within(0, 1)),
      F::number("regain_probability", &Occlusion::regain_probability, "0.25",
                "Probability that a hidden point is seen again at the next frame; 1 / this is the mean length of a gap, frames.",
                within_open(0, 1, true, false)),
      F::other("region", Kind::vec4, "null",
               "[u_min, v_min, u_max, v_max] px: points whose pixel falls inside are hidden (an occluder fixed in the image)."),
  };
  return f;
}

const Fields<CalibrationError>& calibration_error_fields() {
  using F = Fields<CalibrationError>;
  using E = CalibrationError;
  static const F f{
      F::number("fx_rel", &E::fx_rel, "0", "Relative error of the believed fx: fx (1 + fx_rel).", within_open(-1, 1, true, false)),
      F::number("fy_rel", &E::fy_rel, "0", "Relative error of the believed fy.", within_open(-1, 1, true, false)),
      F::number("cx_px", &E::cx_px, "0", "Error of the believed cx, px."),
      F::number("cy_px", &E::cy_px, "0", "Error of the believed cy, px."),
  };
  return f;
}

const Fields<NoiseParams>& noise_fields() {
  using F = Fields<NoiseParams>;
  static const F f{
      F::number("pixel_sigma", &NoiseParams::pixel_sigma, "0", "Gaussian noise added to each measured pixel coordinate, px.", at_least(0)),
      F::other("velocity_sigma", Kind::pair, "[0, 0]",
               "Actuation noise [translation m/s, rotation deg/s] added per component to the executed twist; estimators see the commanded one.",
               at_least(0)),
      F::number("outlier_probability", &NoiseParams::outlier_probability, "0",
                "Probability that a measured point is replaced by a uniform draw in the image.", within(0, 1)),
      F::number("quantization_px", &NoiseParams::quantization_px, "0",
                "Measured pixels rounded to a grid of this pitch after the noise, as a detector of that resolution (1: whole pixels); 0 = off.",
                at_least(0)),
  };
  return f;
}

std::span<const Block> core_blocks() {
  static const std::vector<Block> blocks = {
      {"", "Top level", top_fields().table()},
      {"/camera", "Pinhole camera", camera_fields().table()},
      {"/initial_pose", "A pose (also /desired_pose): translation and exactly one rotation key", pose_fields().table()},
      {"/control", "Control law", control_fields().table()},
      {"/control/adaptive_gain", "ViSP's vpAdaptiveGain", adaptive_gain_fields().table()},
      {"/control/large_projection", "Switch of the large projection law", large_projection_fields().table()},
      {"/control/active_estimation", "Active depth estimation (Spica, Robuffo Giordano & Chaumette 2017)",
       active_estimation_fields().table()},
      {"/noise", "Noise", noise_fields().table()},
      {"/calibration_error", "The camera the controller and the estimators believe", calibration_error_fields().table()},
      {"/occlusion", "Points hidden for stretches", occlusion_fields().table()},
      {"/monte_carlo", "Monte Carlo perturbations, drawn per trial", experiment::monte_carlo_keys()},
      {"/points (grid)", "Point generator: planar grid", experiment::grid_keys()},
      {"/points (cloud)", "Point generator: random cloud in a box", experiment::cloud_keys()},
      {"/points (file)", "Points read from a file", points_file_keys()},
      {"/sweep", "Sweep grid", experiment::sweep_keys()},
      {"/sweep/vary/N", "One sweep axis", experiment::sweep_axis_keys()},
  };
  return blocks;
}

}  // namespace ibvs::config
