// features "points": the spec's Cartesian image points s = (x0, y0, x1, ...).
// The loop takes its closed-form path for them (cartesian_points()); these
// methods are the same maps, used by the generic path and its tests.
#include <fmt/format.h>

#include "ibvs/features/interaction.hpp"
#include "ibvs/features/registry.hpp"

namespace ibvs::features {
std::shared_ptr<const FeatureSet> make_cartesian_points();
namespace {

class CartesianPoints final : public FeatureSet {
 public:
  std::string_view family() const override { return "points"; }
  Eigen::Index rows(Eigen::Index n) const override { return 2 * n; }
  std::string column(Eigen::Index j) const override { return fmt::format("{}_{}", j % 2 ? "y" : "x", j / 2); }
  bool cartesian_points() const override { return true; }
  void features(const FeatureView& v, FeatureWork*, Eigen::Ref<VecX> s) const override { s = v.s; }
  void interaction(const FeatureView& v, const VecX& s, FeatureWork*, Eigen::Ref<MatX6> L) const override {
    for (Eigen::Index i = 0; i < v.z.size(); ++i)
      L.middleRows<2>(2 * i) = interaction_matrix(s[2 * i], s[2 * i + 1], v.z[i]);
  }
};

config::KeyTable keys() { return {}; }

FeatureParse parse(config::ObjectReader&, const FeatureContext&) { return {make_cartesian_points()}; }

}  // namespace

std::shared_ptr<const FeatureSet> make_cartesian_points() { return std::make_shared<CartesianPoints>(); }

extern const FeatureInfo points{"points", "image points (x, y) = (X/Z, Y/Z), the spec's features (default)", keys,
                                false, {}, {}, 3, parse};
}  // namespace ibvs::features
