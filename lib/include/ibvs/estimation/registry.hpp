#pragma once
// Depth estimators chosen at run time by estimator.type. Each estimator lives
// in one file under lib/src/estimation/ and is listed on one line of
// registry.cpp.
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string_view>

#include "ibvs/config/fields.hpp"
#include "ibvs/config/keys.hpp"
#include "ibvs/config/reader.hpp"
#include "ibvs/estimation/depth_estimator.hpp"

namespace ibvs {

/// Makes one estimator for one workspace; safe to call from several threads.
using EstimatorFactory = std::function<std::unique_ptr<DepthEstimator>(const EstimatorSetup&)>;

struct EstimatorInfo {
  std::string_view name;
  std::string_view summary;  // one line for `ibvs estimators`
  config::KeyTable (*keys)();  // its keys besides "type"
  /// Reads and validates its keys (reporting into the reader) and returns a factory.
  EstimatorFactory (*parse)(config::ObjectReader& r);
  /// Bytes of all its buffers for its config block as given (defaults not filled
  /// in) and the point count, estimated before it is built (ibvs/sim/footprint.hpp);
  /// nullptr: a few doubles per point.
  std::uint64_t (*state_bytes)(const nlohmann::json& block, Eigen::Index n_points) = nullptr;
};

std::span<const EstimatorInfo* const> all_estimators();
const EstimatorInfo* find_estimator(std::string_view name);

}  // namespace ibvs
