// estimator "ekf": one extended Kalman filter per point on the same motion
// and measurement models, prior and process noise as `gpf` (point_model), so
// the two compare fairly. Optional chi-square gate against outliers.
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/LU>

#include "ibvs/estimation/registry.hpp"
#include "point_filter.hpp"

namespace ibvs {
namespace {

using namespace point_model;

struct EkfParams {
  FilterCommon common;
  double gate = 0;  // chi^2 threshold on the normalized innovation (2 dof); 0 = off
};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

class Ekf final : public DepthEstimator {
 public:
  Ekf(const EkfParams& p, const EstimatorSetup& s)
      : p_(p),
        dt_(s.dt),
        q_(process_sigma(p.common, s)),
        R_(feature_cov(s.camera, pixel_sigma(p.common, s))),
        belief_(static_cast<std::size_t>(s.n_points)),
        nis_(s.n_points) {}

  void reset() override {
    started_ = false;
    nis_.setConstant(kNaN);
  }

  void estimate(const Frame& f, Rng&, VecX& zhat, VecX& zstd) override {
    const Eigen::Index n = nis_.size();
    nis_.setConstant(kNaN);
    for (Eigen::Index i = 0; i < n; ++i) {
      Gaussian3& g = belief_[static_cast<std::size_t>(i)];
      const Vec2 s = f.s.segment<2>(2 * i);
      if (!started_ || f.k == 0) {
        g = prior_belief(p_.common, i, s, R_);  // paper eq. (9)
      } else {
        predict(p_.common.param, f.cMc_prev, dt_, q_[0], q_[1], g);
        keep_spd(p_.common.param, g.cov, Mat3::Identity() * 1e-6);
        if (f.is_seen(i)) update(g, s, nis_[i]);  // a hidden point: the prediction alone
      }
      zhat[i] = depth(p_.common.param, g.mean);
      zstd[i] = depth_sigma(p_.common.param, g);
    }
    started_ = true;
  }

  std::span<const std::string_view> extra_columns() const override {
    static constexpr std::string_view cols[] = {"nis"};
    return cols;
  }
  void extra_values(Eigen::Ref<MatX> out) const override { out.row(0) = nis_.transpose(); }

 private:
  void update(Gaussian3& g, const Vec2& s, double& nis) const {
    const Param m = p_.common.param;
    const Mat23 H = J_measure(m, g.mean);
    const Vec2 nu = s - measure(m, g.mean);
    const Mat2 S = H * g.cov * H.transpose() + R_;
    const Mat2 Si = S.inverse();
    nis = nu.dot(Si * nu);
    if (p_.gate > 0 && nis > p_.gate) return;  // an outlier: prediction only
    const Eigen::Matrix<double, 3, 2> K = g.cov * H.transpose() * Si;
    const Vec3 mean = g.mean + K * nu;
    if (!in_front(m, mean)) return;  // a linearization far off: keep the prediction
    const Mat3 IKH = Mat3::Identity() - K * H;
    Mat3 P = IKH * g.cov * IKH.transpose() + K * R_ * K.transpose();  // Joseph form: stays symmetric PSD
    keep_spd(m, P, g.cov);
    g.mean = mean;
    g.cov = P;
  }

  EkfParams p_;
  double dt_;
  Vec2 q_;  // assumed twist noise: m/s, rad/s
  Mat2 R_;
  std::vector<Gaussian3> belief_;
  VecX nis_;
  bool started_ = false;
};

const config::Fields<EkfParams>& fields() {
  using F = config::Fields<EkfParams>;
  static const F f{{F::number("chi2_gate", &EkfParams::gate, "0",
                              "Skip the update of a point whose normalized innovation squared exceeds this (2 dof: "
                              "9.21 = 1%, 13.8 = 0.1%); 0 = no gate.",
                              config::at_least(0))},
                   common_fields().table()};
  return f;
}

config::KeyTable keys() { return fields().table(); }

EstimatorFactory parse(config::ObjectReader& r) {
  EkfParams p;
  fields().read(r, p);
  p.common = parse_common(r);
  return [p](const EstimatorSetup& s) { return std::make_unique<Ekf>(p, s); };
}

}  // namespace

namespace estimators {
extern const EstimatorInfo ekf{"ekf", "extended Kalman filter per point on the same model as gpf", keys, parse};
}
}  // namespace ibvs
