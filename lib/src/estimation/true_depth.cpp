// estimator "true": the real depth of every point (an oracle; the ideal case).
#include <cassert>
#include <limits>

#include "ibvs/estimation/registry.hpp"

namespace ibvs {
namespace {

class TrueDepth final : public DepthEstimator {
 public:
  void estimate(const Frame& f, Rng&, VecX& zhat, VecX& zstd) override {
    // Plain loops over buffers sized by the workspace (Eigen's assignment checks
    // and resizes first: half this call's cost for four points).
    const Eigen::Index n = zhat.size();
    assert(f.z_true.size() == n && zstd.size() == n);
    const double* z = f.z_true.data();
    double *zh = zhat.data(), *sd = zstd.data();
    for (Eigen::Index i = 0; i < n; ++i) zh[i] = z[i], sd[i] = std::numeric_limits<double>::quiet_NaN();
  }
};

config::KeyTable keys() { return {}; }

EstimatorFactory parse(config::ObjectReader&) {
  return [](const EstimatorSetup&) { return std::make_unique<TrueDepth>(); };
}

}  // namespace

namespace estimators {
extern const EstimatorInfo true_depth{"true", "the real depth of each point (oracle)", keys, parse};
}
}  // namespace ibvs
