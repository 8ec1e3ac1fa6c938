// features "moments": image moments of the planar object's points, the six
// features of ViSP 3.5's servoMomentPoints (vpFeatureMomentCommon, DISCRETE):
// xn, yn, an, c4, c6, alpha (features/moments.hpp). Normalized by the goal
// image (a*, mu3*, alpha*) and its depth Z*, taken as the goal plane's depth on
// the optical axis (ViSP's example passes cdMo's z: the same for the
// fronto-parallel goals moment servoing uses). The plane in L is fitted to
// the points' depths (estimated; exact for true depths).
#include "ibvs/features/moments.hpp"

#include "ibvs/features/plane.hpp"
#include "ibvs/features/registry.hpp"

namespace ibvs::features {
namespace {

struct Goal final : FeatureWork {
  moments::Reference ref;
};

moments::Plane plane_of(const FeatureView& v) {
  const Vec3 p = inverse_depth_plane(v.s, v.z);
  return {p[0], p[1], p[2]};
}

class Moments final : public FeatureSet {
 public:
  std::string_view family() const override { return "moments"; }
  Eigen::Index rows(Eigen::Index) const override { return 6; }
  std::string column(Eigen::Index j) const override {
    static const char* names[] = {"xn", "yn", "an", "c4", "c6", "alpha"};
    return names[j];
  }
  std::unique_ptr<FeatureWork> make_work(Eigen::Index) const override { return std::make_unique<Goal>(); }
  void desired(const FeatureView& v, FeatureWork* w, Eigen::Ref<VecX> s) const override {
    static_cast<Goal*>(w)->ref = moments::Reference::of_desired(v.s, 1 / plane_of(v).C);
    features(v, w, s);
  }
  void features(const FeatureView& v, FeatureWork* w, Eigen::Ref<VecX> s) const override {
    s = moments::features(v.s, static_cast<const Goal*>(w)->ref);
  }
  void interaction(const FeatureView& v, const VecX&, FeatureWork* w, Eigen::Ref<MatX6> L) const override {
    L = moments::interaction(v.s, plane_of(v), static_cast<const Goal*>(w)->ref);
  }
  void error(const VecX& s, const VecX& s_star, Eigen::Ref<VecX> e) const override {
    e = moments::error(s, s_star);
  }
};

config::KeyTable keys() { return {}; }

FeatureParse parse(config::ObjectReader&, const FeatureContext&) {
  return {std::make_shared<Moments>()};
}

}  // namespace

extern const FeatureInfo image_moments{"moments",
                                 "image moments of a planar set of points: xn, yn, an, c4, c6, alpha (ViSP's "
                                 "vpFeatureMomentCommon, servoMomentPoints)",
                                 keys, false, {}, {}, 3, parse};
}  // namespace ibvs::features
