// estimator "constant": one depth for every point.
#include <limits>

#include "ibvs/estimation/registry.hpp"

namespace ibvs {
namespace {

class ConstantDepth final : public DepthEstimator {
 public:
  explicit ConstantDepth(double depth) : depth_(depth) {}
  void estimate(const Frame&, Rng&, VecX& zhat, VecX& zstd) override {
    zhat.setConstant(depth_);
    zstd.setConstant(std::numeric_limits<double>::quiet_NaN());
  }

 private:
  double depth_;
};

struct ConstantParams {
  double depth = 1;  // m
};

const config::Fields<ConstantParams>& fields() {
  using F = config::Fields<ConstantParams>;
  static const F f{F::number("depth", &ConstantParams::depth, "", "The depth used for every point, m.", config::above(0))};
  return f;
}

config::KeyTable keys() { return fields().table(); }

EstimatorFactory parse(config::ObjectReader& r) {
  ConstantParams p;
  fields().read(r, p);
  return [depth = p.depth](const EstimatorSetup&) { return std::make_unique<ConstantDepth>(depth); };
}

}  // namespace

namespace estimators {
extern const EstimatorInfo constant_depth{"constant", "one fixed depth for all points", keys, parse};
}
}  // namespace ibvs
