#pragma once
// Helpers of the gpf and ekf tests: a small config around an estimator block,
// and one static point seen by a camera that translates between frames.
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ibvs/scenario/config.hpp"

namespace ibvs::test {

using json = nlohmann::json;

inline json base_config(const json& estimator) {
  json j = json::parse(R"({
    "camera": {"fx": 1000, "fy": 1000, "cx": 320, "cy": 240, "width": 640, "height": 480},
    "points": [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]],
    "initial_pose": {"translation": [0.2, 0.1, 1.6], "thetau_deg": [10, -15, 25]},
    "desired_pose": {"translation": [0, 0, 1.0], "thetau_deg": [0, 0, 0]},
    "control": {"gain": 0.5, "dt": 0.04, "max_iterations": 60, "tolerance": 1e-9},
    "noise": {"pixel_sigma": 0.5}, "seed": 3})");
  j["estimator"] = estimator;
  return j;
}

inline std::unique_ptr<DepthEstimator> make(const json& estimator, Eigen::Index n = 1, double pixel_sigma = 0.5) {
  const Config c = config::parse(base_config(estimator), "test.json");
  return c.make_estimator(EstimatorSetup{c.camera, n, pixel_sigma, 0.04});
}

/// Feeds one static point X_w to an estimator while the camera translates by
/// step per frame (pure translation), with exact projections. Returns the
/// depth estimates per frame and the true depths. z_true is NaN: filters must not read it.
struct Run {
  std::vector<double> zhat, zstd, z;
};
inline Run translate(DepthEstimator& est, Vec3 X, const Vec3& step, int frames, Rng& rng, double noise_norm = 0) {
  Run out;
  Rng noise(99, 0);  // its own stream: the measurements do not depend on what the filter draws
  VecX s(2), zt(1), zs(1), zhat(1), zstd(1);
  zt.setConstant(std::numeric_limits<double>::quiet_NaN());
  zs.setConstant(1.0);
  const SE3 T(Mat3::Identity(), -step);  // previous camera frame in the current one
  Twist v = Twist::Zero();
  v.head<3>() = step / 0.04;
  est.reset();
  for (int k = 0; k < frames; ++k) {
    if (k > 0) X = T.act(X);
    s = X.head<2>() / X.z();
    if (noise_norm > 0) {
      const double nu = noise.normal();  // one draw per statement: argument order is unspecified
      s += noise_norm * Vec2(nu, noise.normal());
    }
    const SE3 m = k == 0 ? SE3::identity() : T;
    const Twist vp = k == 0 ? Twist::Zero() : v;
    const Frame f{k, s, zt, zs, m, vp};
    est.estimate(f, rng, zhat, zstd);
    out.zhat.push_back(zhat[0]);
    out.zstd.push_back(zstd[0]);
    out.z.push_back(X.z());
  }
  return out;
}

inline std::vector<std::string> error_paths(const json& estimator) {
  std::vector<std::string> paths;
  try {
    config::parse(base_config(estimator), "test.json");
  } catch (const config::ConfigError& e) {
    for (const auto& d : e.items()) paths.push_back(d.path);
  }
  return paths;
}

}  // namespace ibvs::test
