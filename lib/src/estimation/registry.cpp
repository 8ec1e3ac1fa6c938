#include "ibvs/estimation/registry.hpp"

// One line per estimator: adding an estimator is its file plus a line here.
#define IBVS_FOR_EACH_ESTIMATOR(X) \
  X(true_depth)                    \
  X(desired_depth)                 \
  X(constant_depth)                \
  X(noisy_depth)                   \
  X(gpf)                           \
  X(ekf)                           \
  X(observer)                      \
  X(lsq)

namespace ibvs {

namespace estimators {
#define IBVS_DECLARE(id) extern const EstimatorInfo id;
IBVS_FOR_EACH_ESTIMATOR(IBVS_DECLARE)
#undef IBVS_DECLARE
}  // namespace estimators

std::span<const EstimatorInfo* const> all_estimators() {
#define IBVS_ADDRESS(id) &estimators::id,
  static const EstimatorInfo* const all[] = {IBVS_FOR_EACH_ESTIMATOR(IBVS_ADDRESS)};
#undef IBVS_ADDRESS
  return all;
}

const EstimatorInfo* find_estimator(std::string_view name) {
  for (const EstimatorInfo* e : all_estimators())
    if (e->name == name) return e;
  return nullptr;
}

}  // namespace ibvs
