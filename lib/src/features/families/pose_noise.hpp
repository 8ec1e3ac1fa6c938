#pragma once
// features' pose_translation_sigma and pose_rotation_sigma_deg, shared by the
// families that read a measured pose (pbvs, 2half).
#include "ibvs/config/keys.hpp"
#include "ibvs/config/reader.hpp"
#include "ibvs/features/feature_set.hpp"

namespace ibvs::features {

config::KeyTable pose_noise_keys();
PoseNoise read_pose_noise(config::ObjectReader& r);

}  // namespace ibvs::features
