// estimator "noisy": the real depth times (1 + relative_error) ("bias"), or
// times a fresh (1 + relative_error * N(0,1)) each iteration ("random").
// The paper's "coarse" (10%) and "bad" (20%) depth cases.
#include <algorithm>
#include <limits>

#include "ibvs/camera/pinhole.hpp"
#include "ibvs/estimation/registry.hpp"

namespace ibvs {
namespace {

class NoisyDepth final : public DepthEstimator {
 public:
  NoisyDepth(double rel, bool random) : rel_(rel), random_(random) {}
  bool draws_random() const override { return random_; }
  void estimate(const Frame& f, Rng& rng, VecX& zhat, VecX& zstd) override {
    for (Eigen::Index i = 0; i < zhat.size(); ++i) {
      const double factor = 1.0 + (random_ ? rel_ * rng.normal() : rel_);
      // A draw below zero (|N| > 1/rel) would put the point behind the camera.
      zhat[i] = std::max(f.z_true[i] * factor, kMinDepth);
    }
    zstd.setConstant(std::numeric_limits<double>::quiet_NaN());
  }

 private:
  double rel_;
  bool random_;
};

struct NoisyParams {
  double relative_error = 0;
  bool random = false;  // mode: "random" (a fresh factor each iteration) or "bias"
};

const config::Fields<NoisyParams>& fields() {
  using F = config::Fields<NoisyParams>;
  static const F f{
      F::number("relative_error", &NoisyParams::relative_error, "",
                "Relative depth error (0.1 = 10%); may be negative in bias mode.", config::within(-0.99, 10)),
      F::choice("mode", &NoisyParams::random, "\"bias\"",
                "bias: fixed factor; random: a fresh Gaussian factor every iteration.", {{"bias", false}, {"random", true}}),
  };
  return f;
}

config::KeyTable keys() { return fields().table(); }

EstimatorFactory parse(config::ObjectReader& r) {
  NoisyParams p;
  fields().read(r, p);
  return [p](const EstimatorSetup&) { return std::make_unique<NoisyDepth>(p.relative_error, p.random); };
}

}  // namespace

namespace estimators {
extern const EstimatorInfo noisy_depth{"noisy", "the real depth with a relative error, fixed (bias) or drawn each iteration (random)",
                                       keys, parse};
}
}  // namespace ibvs
