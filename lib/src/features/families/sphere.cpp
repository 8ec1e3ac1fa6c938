// features "sphere": each point's ray on the unit sphere as (phi, theta),
// longitude and colatitude from the optical axis (Corke's IBVS_sph, measured
// here through the pinhole image). Its range R = Z |(x, y, 1)| enters L.
#include <cmath>

#include <fmt/format.h>

#include "ibvs/features/point_features.hpp"
#include "ibvs/features/registry.hpp"

namespace ibvs::features {
namespace {

class SpherePoints final : public FeatureSet {
 public:
  std::string_view family() const override { return "sphere"; }
  Eigen::Index rows(Eigen::Index n) const override { return 2 * n; }
  std::string column(Eigen::Index j) const override { return fmt::format("{}_{}", j % 2 ? "theta" : "phi", j / 2); }
  void features(const FeatureView& v, FeatureWork*, Eigen::Ref<VecX> s) const override {
    for (Eigen::Index i = 0; i < v.z.size(); ++i) s.segment<2>(2 * i) = sphere_point(v.s[2 * i], v.s[2 * i + 1]);
  }
  void interaction(const FeatureView& v, const VecX& s, FeatureWork*, Eigen::Ref<MatX6> L) const override {
    for (Eigen::Index i = 0; i < v.z.size(); ++i) {
      const double x = v.s[2 * i], y = v.s[2 * i + 1];
      const double R = v.z[i] * std::sqrt(1 + x * x + y * y);
      L.middleRows<2>(2 * i) = sphere_interaction(s[2 * i], s[2 * i + 1], R);
    }
  }
  void error(const VecX& s, const VecX& s_star, Eigen::Ref<VecX> e) const override {
    for (Eigen::Index i = 0; i < s.size(); i += 2) {
      e[i] = angle_difference(s[i], s_star[i]);
      e[i + 1] = s[i + 1] - s_star[i + 1];
    }
  }
};

config::KeyTable keys() { return {}; }

FeatureParse parse(config::ObjectReader&, const FeatureContext&) {
  return {std::make_shared<SpherePoints>()};
}

}  // namespace

extern const FeatureInfo sphere{"sphere",
                                "image points on the unit sphere (phi, theta), Corke's spherical IBVS (IBVS_sph)", keys,
                                false, {}, {}, 3, parse};
}  // namespace ibvs::features
