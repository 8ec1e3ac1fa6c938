// features "polar": each point as (rho, theta), ViSP's vpFeaturePointPolar
// (servoSimuFourPoints2DPolarCamVelocityDisplay). A rotation about the optical
// axis is then a change of theta alone: no camera retreat (Chaumette 1998).
#include <fmt/format.h>

#include "ibvs/features/point_features.hpp"
#include "ibvs/features/registry.hpp"

namespace ibvs::features {
namespace {

class PolarPoints final : public FeatureSet {
 public:
  std::string_view family() const override { return "polar"; }
  Eigen::Index rows(Eigen::Index n) const override { return 2 * n; }
  std::string column(Eigen::Index j) const override { return fmt::format("{}_{}", j % 2 ? "theta" : "rho", j / 2); }
  void features(const FeatureView& v, FeatureWork*, Eigen::Ref<VecX> s) const override {
    for (Eigen::Index i = 0; i < v.z.size(); ++i) s.segment<2>(2 * i) = polar_point(v.s[2 * i], v.s[2 * i + 1]);
  }
  void interaction(const FeatureView& v, const VecX& s, FeatureWork*, Eigen::Ref<MatX6> L) const override {
    for (Eigen::Index i = 0; i < v.z.size(); ++i)
      L.middleRows<2>(2 * i) = polar_interaction(s[2 * i], s[2 * i + 1], v.z[i]);
  }
  void error(const VecX& s, const VecX& s_star, Eigen::Ref<VecX> e) const override {
    for (Eigen::Index i = 0; i < s.size(); i += 2) {
      e[i] = s[i] - s_star[i];
      e[i + 1] = angle_difference(s[i + 1], s_star[i + 1]);
    }
  }
};

config::KeyTable keys() { return {}; }

FeatureParse parse(config::ObjectReader&, const FeatureContext&) {
  return {std::make_shared<PolarPoints>()};
}

}  // namespace

extern const FeatureInfo polar{"polar", "image points in polar coordinates (rho, theta), ViSP's vpFeaturePointPolar",
                               keys, false, {}, {}, 3, parse};
}  // namespace ibvs::features
