// The noise of the measured pose of PBVS and 2 1/2 D.
#include "pose_noise.hpp"

#include <cmath>

#include "ibvs/config/fields.hpp"

namespace ibvs::features {

namespace {
constexpr double kDeg = M_PI / 180.0;

const config::Fields<PoseNoise>& fields() {
  using F = config::Fields<PoseNoise>;
  static const F f{
      F::number("pose_translation_sigma", &PoseNoise::translation_sigma, "0",
                "Gaussian noise of each component of the measured translation of cdMc, m.", config::at_least(0)),
      F::number("pose_rotation_sigma_deg", &PoseNoise::rotation_sigma, "0",
                "Gaussian noise of each component of a rotation vector applied to the measured cdRc, deg.",
                config::at_least(0), kDeg),
  };
  return f;
}
}  // namespace

config::KeyTable pose_noise_keys() { return fields().table(); }

PoseNoise read_pose_noise(config::ObjectReader& r) {
  PoseNoise n;
  fields().read(r, n);
  return n;
}

}  // namespace ibvs::features
