// features "2half": 2 1/2 D visual servoing (Malis, Chaumette & Boudet 1999):
// one image point (x, y), its depth, and theta-u of cdRc. depth "Z" servoes
// Z - Z* (ViSP 3.5's servoSimuPoint2DhalfCamVelocity1: vpFeaturePoint,
// vpFeaturePoint3D selectZ, vpFeatureThetaU cdRc); "log_ratio" servoes
// log(Z / Z*) (Malis's choice). Z is the depth estimator's for that point;
// the rotation is the simulation's, with features.pose_noise.
#include <cmath>

#include <fmt/format.h>

#include "ibvs/config/fields.hpp"
#include "ibvs/features/interaction.hpp"
#include "ibvs/features/pose_features.hpp"
#include "ibvs/features/registry.hpp"
#include "pose_noise.hpp"

namespace ibvs::features {

namespace {

enum class Depth { z, log_ratio };

struct Params {
  int point = 0;
  Depth depth = Depth::z;
};

struct Goal final : FeatureWork {
  double z_star = 1;  // Z* of the servoed point
};

class TwoHalf final : public FeatureSet {
 public:
  TwoHalf(Params p, PoseNoise n) : p_(p), noise_(n) {}
  std::string_view family() const override { return "2half"; }
  Eigen::Index rows(Eigen::Index) const override { return 6; }
  std::string column(Eigen::Index j) const override {
    static const char* names[] = {"x", "y", "Z", "tu_x", "tu_y", "tu_z"};
    if (j == 2 && p_.depth == Depth::log_ratio) return "log_Z_ratio";
    return names[j];
  }
  bool reads_pose() const override { return true; }
  PoseNoise pose_noise() const override { return noise_; }
  std::unique_ptr<FeatureWork> make_work(Eigen::Index) const override { return std::make_unique<Goal>(); }
  void desired(const FeatureView& v, FeatureWork* w, Eigen::Ref<VecX> s) const override {
    static_cast<Goal*>(w)->z_star = v.z[p_.point];
    features(v, w, s);
  }
  void features(const FeatureView& v, FeatureWork* w, Eigen::Ref<VecX> s) const override {
    const Eigen::Index i = p_.point;
    const double Z = v.z[i];
    s[0] = v.s[2 * i], s[1] = v.s[2 * i + 1];
    s[2] = p_.depth == Depth::z ? Z : std::log(Z / static_cast<const Goal*>(w)->z_star);
    s.tail<3>() = v.cdMc.thetau();
  }
  void interaction(const FeatureView& v, const VecX& s, FeatureWork*, Eigen::Ref<MatX6> L) const override {
    const double x = s[0], y = s[1], Z = v.z[p_.point];
    L.setZero();
    L.topRows<2>() = interaction_matrix(x, y, Z);
    if (p_.depth == Depth::z)  // vpFeaturePoint3D::interaction, selectZ: X = x Z, Y = y Z
      L.row(2) << 0, 0, -1, -y * Z, x * Z, 0;
    else
      L.row(2) << 0, 0, -1 / Z, -y, x, 0;
    L.bottomRightCorner<3, 3>() = thetau_interaction(s.tail<3>());
  }

 private:
  Params p_;
  PoseNoise noise_;
};

const config::Fields<Params>& fields() {
  using F = config::Fields<Params>;
  static const F f{
      F::integer("point", &Params::point, "0", "Index in /points of the image point servoed.", config::within(0, 1e6)),
      F::choice("depth", &Params::depth, "\"Z\"",
                "The depth feature: Z, its difference Z - Z* (ViSP's vpFeaturePoint3D); log_ratio, log(Z / Z*) (Malis).",
                {{"Z", Depth::z}, {"log_ratio", Depth::log_ratio}}),
  };
  return f;
}

config::KeyTable keys() {
  static const std::vector<config::KeySpec> k = [] {
    std::vector<config::KeySpec> all(fields().table().begin(), fields().table().end());
    for (const auto& p : pose_noise_keys()) all.push_back(p);
    return all;
  }();
  return k;
}

FeatureParse parse(config::ObjectReader& r, const FeatureContext& ctx) {
  Params p;
  fields().read(r, p);
  if (ctx.points && p.point >= ctx.points->cols())
    r.diag().error(r.path_of("point"),
                   fmt::format("expected the index of one of the {} points, found {}", ctx.points->cols(), p.point));
  return {std::make_shared<TwoHalf>(p, read_pose_noise(r))};
}

}  // namespace

extern const FeatureInfo two_half{"2half",
                                  "2 1/2 D: one image point, its depth (Z or log Z/Z*) and theta-u of cdRc (Malis)",
                                  keys, false, {}, {}, 1, parse};
}  // namespace ibvs::features
