// estimator "lsq": Corke's least-squares depth from two consecutive frames
// (Robotics, Vision and Control, 3rd ed., sec. 15.2; Machine Vision Toolbox
// `IBVS(..., depthest=True)`). Per point, the optical flow minus its
// rotational part is the translational part of the interaction matrix times
// 1/Z:  b = a / Z,  so  eta = a.b / a.a  estimates 1/Z (docs/lsq.md).
//
// variant "mvtb": the toolbox exactly (Jacobian at the current features, the
// step as d = [t, vex(R - I)], smoothing in Z from 0, no guards).
// variant "robust": exact two-view geometry (the previous feature derotated by
// the commanded rotation, so eta = 1/Z of the current frame), smoothing in
// 1/Z as an exponentially weighted least squares over the frames with the
// estimate carried through the commanded motion, a gate on the expected
// translational flow against the pixel noise, a depth clamp.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <fmt/format.h>

#include "ibvs/estimation/registry.hpp"

namespace ibvs {
namespace {

enum class Variant { robust, mvtb };

struct LsqParams {
  Variant variant = Variant::robust;
  config::PerPoint prior_depth{1.0, {}};  // m, for all points or one each
  double alpha = 0.99;           // smoothing factor (mvtb: blend in Z; robust: forgetting of past frames)
  double gate = 3.0;             // robust: minimum expected translational flow, in pixel sigmas
  double min_pixel_sigma = 0.2;  // px, floor of the noise the gate compares with
  double z_min = 0.05, z_max = 20.0;  // robust: depth clamp, m
};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

class Lsq final : public DepthEstimator {
 public:
  Lsq(const LsqParams& p, const EstimatorSetup& s)
      : p_(p),
        fx_(s.camera.fx),
        fy_(s.camera.fy),
        sigma_(std::max(s.pixel_sigma, p.min_pixel_sigma)),
        s_prev_(2 * s.n_points),
        state_(s.n_points),
        info_(s.n_points),
        z_last_(s.n_points),
        flow_(s.n_points),
        used_(s.n_points),
        s_carry_(2 * s.n_points),
        z_carry_(s.n_points),
        seen_prev_(s.n_points) {}

  void reset() override { started_ = false; }

  void estimate(const Frame& f, Rng&, VecX& zhat, VecX& zstd) override {
    zstd.setConstant(kNaN);
    if (!started_ || f.k == 0) {
      start(zhat);
      s_prev_ = f.s;
      s_carry_ = f.s, z_carry_ = zhat, seen_prev_.setOnes();
      started_ = true;
      return;
    }
    if (p_.variant == Variant::mvtb)
      mvtb(f, zhat);
    else
      robust(f, zhat);
    s_prev_ = f.s;
    if (f.seen) carry_hidden(f, zhat);
  }

  std::span<const std::string_view> extra_columns() const override {
    static constexpr std::string_view cols[] = {"flow_px", "update"};
    return cols;
  }
  void extra_values(Eigen::Ref<MatX> out) const override {
    out.row(0) = flow_.transpose();
    out.row(1) = used_.transpose();
  }

 private:
  /// First frame: nothing to compare with. The toolbox uses the true depth
  /// there (and its smoothed state starts at 0); ibvs uses the prior.
  void start(VecX& zhat) {
    for (Eigen::Index i = 0; i < zhat.size(); ++i) zhat[i] = p_.prior_depth[i];
    z_last_ = zhat;
    if (p_.variant == Variant::mvtb)
      state_.setZero();
    else
      for (Eigen::Index i = 0; i < state_.size(); ++i) state_[i] = 1 / std::clamp(p_.prior_depth[i], p_.z_min, p_.z_max);
    info_.setZero();
    flow_.setConstant(kNaN);
    used_.setConstant(kNaN);
  }

  /// The toolbox's step, in its pixel units: J = visjac_p(p_k, 1) at the
  /// current features against d = [t, vex(R - I)] of Td, the current camera
  /// frame in the previous one (Td = cMc_prev^-1); b = dp - Jw d_w, a = Jv d_v,
  /// eta = a.b / a.a, theta <- (1 - alpha) / eta + alpha theta. No guards.
  void mvtb(const Frame& f, VecX& zhat) {
    const SE3 Td = f.cMc_prev.inverse();
    const Vec3& t = Td.translation();
    const Mat3& R = Td.rotation();
    const Vec3 w(0.5 * (R(2, 1) - R(1, 2)), 0.5 * (R(0, 2) - R(2, 0)), 0.5 * (R(1, 0) - R(0, 1)));
    for (Eigen::Index i = 0; i < state_.size(); ++i) {
      const double x = f.s[2 * i], y = f.s[2 * i + 1];
      const Vec2 a(fx_ * (-t.x() + x * t.z()), fy_ * (-t.y() + y * t.z()));
      const double rx = x * y * w.x() - (1 + x * x) * w.y() + y * w.z();  // Lw d_w, normalized
      const double ry = (1 + y * y) * w.x() - x * y * w.y() - x * w.z();
      const Vec2 b(fx_ * (x - s_prev_[2 * i]) - fx_ * rx, fy_ * (y - s_prev_[2 * i + 1]) - fy_ * ry);
      const double eta = a.dot(b) / a.squaredNorm();
      flow_[i] = a.norm() / z_last_[i];
      state_[i] = (1 - p_.alpha) / eta + p_.alpha * state_[i];
      used_[i] = 1;
      zhat[i] = state_[i];
    }
    z_last_ = zhat;
  }

  /// /occlusion: a point without a flow (hidden now or at the previous frame)
  /// keeps its depth carried through the commanded motion, and a hidden one its
  /// feature too, X = Z_prev cMc_prev (x_prev, y_prev, 1), so that the flow
  /// resumes from where it should be when it is seen again.
  void carry_hidden(const Frame& f, VecX& zhat) {
    for (Eigen::Index i = 0; i < state_.size(); ++i) {
      const bool now = f.is_seen(i), before = seen_prev_[i] != 0;
      seen_prev_[i] = now;
      if (now && before) continue;
      const Vec3 X = f.cMc_prev.act(z_carry_[i] * Vec3(s_carry_[2 * i], s_carry_[2 * i + 1], 1));
      const double z = std::clamp(X.z(), p_.z_min, p_.z_max);
      zhat[i] = z, z_last_[i] = z;
      state_[i] = p_.variant == Variant::mvtb ? z : 1 / z;
      flow_[i] = kNaN, used_[i] = 0;
      if (!now) s_prev_.segment<2>(2 * i) = X.head<2>() / X.z();
    }
    s_carry_ = s_prev_, z_carry_ = zhat;
  }

  /// Exact two views: X = Z_p R^T (x_p, y_p, 1) - T in the current frame, with
  /// R^T, -T the rotation and translation of cMc_prev. With q the derotated
  /// previous feature, (x - q) Z = a, a = (q_x T_z - T_x, q_y T_z - T_y), so
  /// eta = 1/Z of the current frame, for any rigid motion.
  void robust(const Frame& f, VecX& zhat) {
    const Mat3& Rc = f.cMc_prev.rotation();
    const Vec3 T = -f.cMc_prev.translation();
    const double rho_lo = 1 / p_.z_max, rho_hi = 1 / p_.z_min;
    for (Eigen::Index i = 0; i < state_.size(); ++i) {
      const Vec3 p = Rc * Vec3(s_prev_[2 * i], s_prev_[2 * i + 1], 1);
      // The previous estimate carried through the commanded motion.
      const double z_prev = 1 / state_[i];
      const double z_pred = std::clamp(p.z() * z_prev - T.z(), p_.z_min, p_.z_max);
      double rho = 1 / z_pred;
      flow_[i] = kNaN;
      used_[i] = 0;
      if (p.z() > 0) {
        // Its information, through d rho_pred / d rho = p_z (rho_pred / rho)^2.
        const double g = p.z() * (rho * z_prev) * (rho * z_prev);
        info_[i] /= g * g;
        const double qx = p.x() / p.z(), qy = p.y() / p.z();
        const Vec2 a(fx_ * (qx * T.z() - T.x()), fy_ * (qy * T.z() - T.y()));
        const Vec2 b(fx_ * (f.s[2 * i] - qx), fy_ * (f.s[2 * i + 1] - qy));
        const double w = a.squaredNorm();  // information of this frame's eta, times 2 sigma^2
        flow_[i] = std::sqrt(w) / z_pred;  // expected translational flow, px
        if (flow_[i] >= p_.gate * sigma_ && w > 0) {
          // Exponentially weighted least squares of b = a rho over the frames:
          // the first informative frame gives eta itself (the prior has no weight).
          const double eta = std::clamp(a.dot(b) / w, rho_lo, rho_hi);
          const double past = p_.alpha * info_[i];
          rho = (past * rho + w * eta) / (past + w);
          info_[i] = past + w;
          used_[i] = 1;
        }
      }
      state_[i] = rho;
      zhat[i] = 1 / rho;
    }
  }

  LsqParams p_;
  double fx_, fy_, sigma_;
  VecX s_prev_;                 // features of the previous frame
  VecX state_;                  // mvtb: smoothed depth theta; robust: inverse depth rho
  VecX info_;                   // robust: weight of the past frames in rho (0: only the prior)
  VecX z_last_;                 // mvtb: the depths of the previous frame
  VecX flow_, used_;
  VecX s_carry_, z_carry_;  // /occlusion: the previous frame's features (carried where hidden) and depths
  VecX seen_prev_;          // /occlusion: 1 where the point was seen at the previous frame
  bool started_ = false;
};

const config::Fields<LsqParams>& fields() {
  using F = config::Fields<LsqParams>;
  using P = LsqParams;
  using config::above;
  using config::at_least;
  static const F f{
      F::choice("variant", &P::variant, "\"robust\"",
                "mvtb: the Machine Vision Toolbox's estimator exactly (smoothing in Z from 0, Jacobian at the current "
                "features, no guards); robust: exact two-view geometry, smoothing in 1/Z carried through the motion, gate "
                "and clamp.",
                {{"mvtb", Variant::mvtb}, {"robust", Variant::robust}}),
      F::per_point("prior_depth", &P::prior_depth, "1",
                   "Depth of the points until their first informative frame, m, one for all or one per point (mvtb: "
                   "at the first frame only, where the toolbox uses the true depth).",
                   above(0)),
      // Its default depends on the variant: read below.
      F::other("smoothing", config::Kind::number, "null",
               "Smoothing factor alpha in [0, 1) (default 0.8 for mvtb, 0.99 for robust). mvtb: theta <- alpha theta + "
               "(1 - alpha) / eta, in Z from 0; robust: the weight of the past frames in a least squares of 1/Z over all "
               "frames (each weighted by its information).",
               config::within_open(0, 1, false, true)),
      F::number("gate", &P::gate, "3",
                "robust: use a frame only when the expected translational flow |a|/Z reaches this many pixel sigmas "
                "(its estimate of 1/Z then has a relative error <= sqrt(2)/gate); 0 = no gate.",
                at_least(0)),
      F::number("min_pixel_sigma", &P::min_pixel_sigma, "0.2",
                "robust: floor of the pixel noise the gate compares with, px (noise.pixel_sigma when larger).", above(0)),
      F::number("min_depth", &P::z_min, "0.05", "robust: the depth is clamped to [min_depth, max_depth], m.", above(0)),
      F::number("max_depth", &P::z_max, "20", "robust: upper end of the depth clamp, m.", above(0)),
  };
  return f;
}

config::KeyTable keys() { return fields().table(); }

EstimatorFactory parse(config::ObjectReader& r) {
  LsqParams p;
  fields().read(r, p);
  p.alpha = r.has("smoothing") && !r.raw("smoothing")->is_null() ? r.number("smoothing")
            : p.variant == Variant::mvtb                               ? 0.8
                                                                       : 0.99;
  if (!(p.z_min < p.z_max))
    r.diag().error(r.path_of("max_depth"),
                   fmt::format("expected max_depth > min_depth ({}), found {}", p.z_min, p.z_max));
  if (p.variant == Variant::mvtb) {
    for (const char* key : {"gate", "min_pixel_sigma", "min_depth", "max_depth"})
      if (r.has(key)) r.diag().error(r.path_of(key), "applies to variant \"robust\" only; \"mvtb\" has no guards");
  }
  return [p](const EstimatorSetup& s) { return std::make_unique<Lsq>(p, s); };
}

}  // namespace

namespace estimators {
extern const EstimatorInfo lsq{"lsq", "Corke's least-squares depth from two consecutive frames (RVC, MVTB)", keys,
                               parse};
}
}  // namespace ibvs
