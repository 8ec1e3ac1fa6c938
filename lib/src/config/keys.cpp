#include "ibvs/config/keys.hpp"

#include <fmt/format.h>

#include "ibvs/config/params.hpp"

namespace ibvs::config {

namespace {
std::string num(double x) { return fmt::format("{}", x); }
}  // namespace

std::string describe_range(const KeySpec& k) {
  const bool has_lo = k.lo > -kInf, has_hi = k.hi < kInf;
  if (has_lo && has_hi)
    return fmt::format("must be in {}{}, {}{}", k.lo_open ? '(' : '[', num(k.lo), num(k.hi),
                       k.hi_open ? ')' : ']');
  if (has_lo) return fmt::format("must be {} {}", k.lo_open ? ">" : ">=", num(k.lo));
  if (has_hi) return fmt::format("must be {} {}", k.hi_open ? "<" : "<=", num(k.hi));
  return "";
}

std::string describe_type(const KeySpec& k) {
  switch (k.kind) {
    case Kind::number: return "a number";
    case Kind::integer: return "an integer";
    case Kind::boolean: return "true or false";
    case Kind::string: {
      if (k.choices.empty()) return "a string";
      std::string s = "one of ";
      for (std::size_t i = 0; i < k.choices.size(); ++i)
        s += fmt::format("{}\"{}\"", i ? ", " : "", k.choices[i]);
      return s;
    }
    case Kind::vec3: return "an array of 3 numbers";
    case Kind::vec4: return "an array of 4 numbers";
    case Kind::array: return "an array";
    case Kind::object: return "an object";
  }
  return "a value";
}

const KeySpec* find_key(KeyTable table, std::string_view name) {
  for (const auto& k : table)
    if (k.name == name) return &k;
  return nullptr;
}

// ---- the core tables -------------------------------------------------------

namespace {

const std::vector<KeySpec> kTop = {
    {"name", Kind::string, "\"ibvs\"", "Experiment name, copied into summaries."},
    {"camera", Kind::object, "", "Pinhole intrinsics and image size (see /camera)."},
    {"points", Kind::array, "", "Object-frame points [[X, Y, Z], ...] in metres, at least 3; or a generator {\"generator\": \"grid\" | \"cloud\", ...} (see /points)."},
    {"initial_pose", Kind::object, "", "cMo at the start (see /initial_pose)."},
    {"desired_pose", Kind::object, "", "cMo at the goal; the desired image is taken there."},
    {"control", Kind::object, "{}", "Control law, step and stopping rules (see /control)."},
    {"estimator", Kind::object, "{\"type\": \"true\"}", "Depth estimator (see `ibvs estimators`)."},
    {"noise", Kind::object, "{}", "Measurement and actuation noise (see /noise)."},
    {"seed", Kind::integer, "1", "Seed of every random draw; trial k uses the stream (seed, k).", 0,
     4.6e18},
    {"monte_carlo", Kind::object, "null", "Per-trial perturbations of `ibvs mc` (see /monte_carlo)."},
    {"sweep", Kind::object, "null", "Keys `ibvs sweep` varies (see /sweep)."},
};

const std::vector<KeySpec> kCamera = {
    {"fx", Kind::number, "", "Focal length along x, px.", 0, kInf, true},
    {"fy", Kind::number, "", "Focal length along y, px.", 0, kInf, true},
    {"cx", Kind::number, "", "Principal point x, px."},
    {"cy", Kind::number, "", "Principal point y, px."},
    {"width", Kind::integer, "", "Image width, px.", 1, 1e6},
    {"height", Kind::integer, "", "Image height, px.", 1, 1e6},
};

const std::vector<KeySpec> kPose = {
    {"translation", Kind::vec3, "", "t of cMo, metres: the object origin in the camera frame."},
    {"thetau_deg", Kind::vec3, "null", "Rotation as axis*angle (ViSP's theta-u), degrees."},
    {"rpy_deg", Kind::vec3, "null", "Rotation as [roll, pitch, yaw], degrees; R = Rz(yaw) Ry(pitch) Rx(roll)."},
    {"quaternion", Kind::vec4, "null", "Rotation as [w, x, y, z]; normalized on read."},
};

const std::vector<KeySpec> kControl = {
    {"gain", Kind::number, "0.5", "Constant gain lambda of v = -lambda pinv(L) e.", 0, kInf, true},
    {"dt", Kind::number, "0.04", "Sampling period, s: each velocity is held this long.", 0, kInf, true},
    {"interaction", Kind::string, "\"current\"", "Which L_hat: at the current features and estimated depths, at the desired ones, or their mean.",
     -kInf, kInf, false, false, {"current", "desired", "mean"}},
    {"max_iterations", Kind::integer, "1000", "At most this many camera motions: the last row is iteration max_iterations (ViSP's count).", 1, 1e8},
    {"tolerance", Kind::number, "1e-5", "Converged when ||e|| (normalized) falls below this.", 0, kInf, true},
    {"adaptive_gain", Kind::object, "null", "ViSP's adaptive gain {lambda_0, lambda_inf, slope_0}; replaces gain."},
    {"max_translation_velocity", Kind::number, "0", "Saturation of |v|, m/s; 0 = off. Scales the whole twist.", 0, kInf},
    {"max_rotation_velocity_deg", Kind::number, "0", "Saturation of |w|, deg/s; 0 = off. Scales the whole twist.", 0, kInf},
    {"divergence_factor", Kind::number, "100", "Diverged when ||e|| exceeds this times max(||e_0||, tolerance).", 1, kInf, true},
};

const std::vector<KeySpec> kAdaptive = {
    {"lambda_0", Kind::number, "", "Gain at ||pinv(L) e||_inf = 0.", 0, kInf, true},
    {"lambda_inf", Kind::number, "", "Gain for large errors.", 0, kInf, true},
    {"slope_0", Kind::number, "", "Slope of lambda at 0.", 0, kInf, true},
};

const std::vector<KeySpec> kNoise = {
    {"pixel_sigma", Kind::number, "0", "Gaussian noise added to each measured pixel coordinate, px.", 0, kInf},
    {"velocity_sigma", Kind::array, "[0, 0]", "Actuation noise [translation m/s, rotation deg/s] added per component to the executed twist; estimators see the commanded one."},
    {"outlier_probability", Kind::number, "0", "Probability that a measured point is replaced by a uniform draw in the image.", 0, 1},
};

const std::vector<Block> kBlocks = {
    {"", "Top level", kTop},
    {"/camera", "Pinhole camera", kCamera},
    {"/initial_pose", "A pose (also /desired_pose): translation and exactly one rotation key", kPose},
    {"/control", "Control law", kControl},
    {"/control/adaptive_gain", "ViSP's vpAdaptiveGain", kAdaptive},
    {"/noise", "Noise", kNoise},
    {"/monte_carlo", "Monte Carlo perturbations, drawn per trial", experiment::monte_carlo_keys()},
    {"/points (grid)", "Point generator: planar grid", experiment::grid_keys()},
    {"/points (cloud)", "Point generator: random cloud in a box", experiment::cloud_keys()},
    {"/sweep", "Sweep grid", experiment::sweep_keys()},
    {"/sweep/vary/N", "One sweep axis", experiment::sweep_axis_keys()},
};

}  // namespace

KeyTable top_keys() { return kTop; }
KeyTable camera_keys() { return kCamera; }
KeyTable pose_keys() { return kPose; }
KeyTable control_keys() { return kControl; }
KeyTable adaptive_gain_keys() { return kAdaptive; }
KeyTable noise_keys() { return kNoise; }
std::span<const Block> core_blocks() { return kBlocks; }

}  // namespace ibvs::config
