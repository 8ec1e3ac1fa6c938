// features "pbvs": position-based servoing on cdMc, the current camera frame in
// the desired one: s = (t of cdMc, theta-u of cdRc), s* = 0 (ViSP 3.5's
// servoSimu3D_cdMc_CamVelocity: vpFeatureTranslation cdMc, vpFeatureThetaU cdRc).
// The pose is the simulation's, with the configured noise (features.pose_noise);
// the scene's points must stay in view, as a pose is computed from them.
#include <fmt/format.h>

#include "ibvs/config/fields.hpp"
#include "ibvs/features/pose_features.hpp"
#include "ibvs/features/registry.hpp"
#include "pose_noise.hpp"

namespace ibvs::features {

namespace {

class Pbvs final : public FeatureSet {
 public:
  explicit Pbvs(PoseNoise n) : noise_(n) {}
  std::string_view family() const override { return "pbvs"; }
  Eigen::Index rows(Eigen::Index) const override { return 6; }
  std::string column(Eigen::Index j) const override {
    static const char* names[] = {"cdtc_x", "cdtc_y", "cdtc_z", "tu_x", "tu_y", "tu_z"};
    return names[j];
  }
  bool reads_pose() const override { return true; }
  bool reads_depths() const override { return false; }
  PoseNoise pose_noise() const override { return noise_; }
  void features(const FeatureView& v, FeatureWork*, Eigen::Ref<VecX> s) const override {
    s.head<3>() = v.cdMc.translation();
    s.tail<3>() = v.cdMc.thetau();
  }
  void interaction(const FeatureView& v, const VecX& s, FeatureWork*, Eigen::Ref<MatX6> L) const override {
    L.setZero();
    L.topLeftCorner<3, 3>() = v.cdMc.rotation();
    L.bottomRightCorner<3, 3>() = thetau_interaction(s.tail<3>());
  }

 private:
  PoseNoise noise_;
};

config::KeyTable keys() { return pose_noise_keys(); }

FeatureParse parse(config::ObjectReader& r, const FeatureContext&) {
  return {std::make_shared<Pbvs>(read_pose_noise(r))};
}

}  // namespace

extern const FeatureInfo pbvs{"pbvs",
                              "position-based: t and theta-u of cdMc (ViSP's vpFeatureTranslation + vpFeatureThetaU)",
                              keys,
                              false,
                              "true",
                              "PBVS has no unknowns: its pose comes from the simulation, with features.pose_noise",
                              1, parse};
}  // namespace ibvs::features
