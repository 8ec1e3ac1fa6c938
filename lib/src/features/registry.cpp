#include "ibvs/features/registry.hpp"

// One line per family: adding a family is its file plus a line here.
#define IBVS_FOR_EACH_FEATURES(X) \
  X(points)                       \
  X(polar)                        \
  X(sphere)                       \
  X(pbvs)                         \
  X(two_half)                     \
  X(image_moments)                \
  X(lines)                        \
  X(circle)

namespace ibvs {

namespace features {
#define IBVS_DECLARE(id) extern const FeatureInfo id;
IBVS_FOR_EACH_FEATURES(IBVS_DECLARE)
#undef IBVS_DECLARE
std::shared_ptr<const FeatureSet> make_cartesian_points();
}  // namespace features

std::span<const FeatureInfo* const> all_features() {
#define IBVS_ADDRESS(id) &features::id,
  static const FeatureInfo* const all[] = {IBVS_FOR_EACH_FEATURES(IBVS_ADDRESS)};
#undef IBVS_ADDRESS
  return all;
}

const FeatureInfo* find_features(std::string_view name) {
  for (const FeatureInfo* f : all_features())
    if (f->name == name) return f;
  return nullptr;
}

std::shared_ptr<const FeatureSet> cartesian_points() {
  static const std::shared_ptr<const FeatureSet> p = features::make_cartesian_points();
  return p;
}

}  // namespace ibvs
