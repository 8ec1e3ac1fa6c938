#pragma once
// The core blocks of a config, each a Fields table: every key's entry and the
// member of Config it fills, in one line (config/fields.hpp). load.cpp reads
// through them; `ibvs keys`, docs/config-reference.md and the JSON Schema
// (scenario/schema.hpp) list them.
#include <span>

#include "ibvs/config/fields.hpp"
#include "ibvs/config/keys.hpp"
#include "ibvs/scenario/config.hpp"

namespace ibvs::config {

const Fields<Config>& top_fields();
const Fields<Pinhole>& camera_fields();
/// translation and the three rotation forms, of which exactly one is given (read by load.cpp).
const Fields<SE3>& pose_fields();
const Fields<Config>& control_fields();
const Fields<AdaptiveGain>& adaptive_gain_fields();
const Fields<LargeProjection>& large_projection_fields();
const Fields<ActiveEstimation>& active_estimation_fields();
const Fields<NoiseParams>& noise_fields();
const Fields<CalibrationError>& calibration_error_fields();
const Fields<Occlusion>& occlusion_fields();

/// Every block, in the order `ibvs keys` prints them.
std::span<const Block> core_blocks();

}  // namespace ibvs::config
