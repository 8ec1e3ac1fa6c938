#pragma once
// Feature families chosen at run time by features.type. Each family lives in
// one file under lib/src/features/families/ and is listed on one line of
// lib/src/features/registry.cpp.
#include <memory>
#include <span>
#include <string_view>

#include "ibvs/config/keys.hpp"
#include "ibvs/config/reader.hpp"
#include "ibvs/features/feature_set.hpp"

namespace ibvs {

/// What a family's parse() reads besides its own block.
struct FeatureContext {
  const Points3* points = nullptr;  // the config's /points (null when the family supplies its own)
  std::string config_file;          // the config's path: files it names are relative to its folder
};

struct FeatureParse {
  std::shared_ptr<const FeatureSet> set;
  /// Scene points the family brings with it (a line's two points, a circle's
  /// contour): empty when it servoes on /points.
  Points3 points = Points3(3, 0);
};

struct FeatureInfo {
  std::string_view name;
  std::string_view summary;     // one line for `ibvs keys` and the docs
  config::KeyTable (*keys)();   // its keys besides "type"
  /// Whether the scene's points come from the family's own keys (then /points must be absent).
  bool own_points = false;
  /// Which estimators serve it: nullptr = every depth estimator; else the one
  /// name it accepts, with the reason others cannot work.
  std::string_view only_estimator = {};
  std::string_view only_reason = {};
  /// The fewest /points it servoes on (3 for point features: rank 6).
  int min_points = 3;
  /// Reads and validates its keys (reporting into the reader).
  FeatureParse (*parse)(config::ObjectReader& r, const FeatureContext& ctx);
};

std::span<const FeatureInfo* const> all_features();
const FeatureInfo* find_features(std::string_view name);
/// The spec's Cartesian points: the default when /features is absent.
std::shared_ptr<const FeatureSet> cartesian_points();

}  // namespace ibvs
