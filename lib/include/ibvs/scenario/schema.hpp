#pragma once
// The JSON Schema of a config, generated from the key tables (config::core_blocks()
// and each estimator's keys()). share/schema/config.schema.json is this output,
// committed for editors; ctest schema.generated_is_fresh fails when it is stale.
#include <nlohmann/json.hpp>

namespace ibvs::config {

/// The whole schema (draft 2020-12), keys in table order.
nlohmann::ordered_json config_schema();

}  // namespace ibvs::config
