// estimator "observer": the deterministic nonlinear observer of each point's
// inverse depth from the known camera twist (De Luca, Oriolo & Robuffo
// Giordano, IJRR 2008; Spica & Robuffo Giordano, CDC 2013), planar or
// spherical projection, critically damped gains from |Omega|, discretized as
// exact rigid prediction + closed-form innovation correction (observer.hpp,
// docs/observer.md). Draws nothing, allocates nothing in estimate().
#include "ibvs/estimation/observer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include "ibvs/estimation/registry.hpp"

namespace ibvs::observer {

Vec3 feature(Projection p, const Vec2& s) {
  const Vec3 h(s.x(), s.y(), 1.0);
  return p == Projection::planar ? h : Vec3(h.normalized());
}

State state_of_point(Projection p, const Vec3& X) {
  if (p == Projection::planar) return {X / X.z(), 1.0 / X.z()};
  const double r = X.norm();
  return {X / r, 1.0 / r};
}

Vec3 omega(Projection p, const Vec3& xi, const Twist& v) {
  const Vec3 lin = v.head<3>();
  if (p == Projection::planar) return {xi.x() * lin.z() - lin.x(), xi.y() * lin.z() - lin.y(), 0.0};
  return xi * xi.dot(lin) - lin;
}

Vec3 f_m(Projection p, const Vec3& xi, const Twist& v) {
  const Vec3 w = v.tail<3>();
  if (p == Projection::planar) {
    const double x = xi.x(), y = xi.y();
    return {x * y * w.x() - (1 + x * x) * w.y() + y * w.z(), (1 + y * y) * w.x() - x * y * w.y() - x * w.z(), 0.0};
  }
  return xi.cross(w);
}

double f_u(Projection p, const Vec3& xi, double chi, const Twist& v) {
  if (p == Projection::planar) return v[2] * chi * chi + (xi.y() * v[3] - xi.x() * v[4]) * chi;
  return chi * chi * xi.dot(v.head<3>());
}

double parallel_gain(const Gains& g, double sigma) {
  return g.critical ? std::max(2 * std::sqrt(g.alpha) * sigma, g.h) : g.h;
}

bool predict(Projection p, const SE3& cMc_prev, State& e) {
  // chi X_new = R xi + chi t: no division by chi, so a far point (chi -> 0) is fine.
  const Vec3 q = cMc_prev.rotation() * e.xi + e.chi * cMc_prev.translation();
  const double n = p == Projection::planar ? q.z() : q.norm();
  if (!(q.z() > 0 && std::isfinite(n))) return false;
  e.xi = q / n;
  e.chi /= n;
  return true;
}

namespace {
/// (1 - exp(-c dt)) / c, -> dt as c -> 0 (the integral of exp(-c t) over dt).
double phi(double c, double dt) { return c > 0 ? -std::expm1(-c * dt) / c : dt; }
}  // namespace

void correct(Projection p, const Gains& g, const Vec3& xi, const Vec3& Omega_T, double dt, State& e) {
  const Vec3 xt = xi - e.xi;  // innovation
  const double sigma = Omega_T.norm();
  // H = c I (c = parallel_gain), so exp(-H dt) = exp(-c dt) I and H^-1 (I - exp(-H dt)) = phi I;
  // only the innovation along Omega^T (Omega xt = sigma u.xt) carries depth information.
  const double c = parallel_gain(g, sigma);
  e.xi = xi - std::exp(-c * dt) * xt;
  if (sigma > 0) e.chi += g.alpha * phi(c, dt) * Omega_T.dot(xt);
  if (p == Projection::spherical) e.xi.normalize();
}

void clamp(State& e, double z_min, double z_max) {
  e.chi = std::clamp(e.chi, e.xi.z() / z_max, e.xi.z() / z_min);
}

bool step(Projection p, const Gains& g, const SE3& cMc_prev, const Twist& v, double dt, const Vec3& xi,
          double z_min, double z_max, State& e) {
  const bool ok = predict(p, cMc_prev, e);
  if (ok) {
    correct(p, g, xi, omega(p, xi, v), dt, e);
  } else {
    e.xi = xi;
  }
  clamp(e, z_min, z_max);
  return ok;
}

}  // namespace ibvs::observer

namespace ibvs {
namespace {

struct ObserverParams {
  observer::Projection projection = observer::Projection::planar;
  observer::Gains gains;
  config::PerPoint prior_depth{1.0, {}};  // m, for all points or one each
  double z_min = 0.01, z_max = 100;
};

class Observer final : public DepthEstimator {
 public:
  Observer(const ObserverParams& p, const EstimatorSetup& s)
      : p_(p), dt_(s.dt), est_(static_cast<std::size_t>(s.n_points)), excitation_(s.n_points), tau_(s.n_points) {}

  void reset() override {
    started_ = false;
    clamped_ = 0;
    excitation_.setZero();
    tau_.setZero();
  }

  /// No variance, but a convergence model: the linear error dynamics of
  /// docs/observer.md have the slowest rate r = (c - sqrt(max(0, c^2 - 4 alpha sigma^2))) / 2
  /// (sqrt(alpha) sigma when critically damped); with tau = sum r dt, the
  /// critically damped error keeps the fraction (1 + tau) e^-tau of its start.
  bool uncertainty(const VecX&, const VecX&, Eigen::Ref<VecX> u) const override {
    for (Eigen::Index i = 0; i < u.size(); ++i) u[i] = (1 + tau_[i]) * std::exp(-tau_[i]);
    return true;
  }

  void estimate(const Frame& f, Rng&, VecX& zhat, VecX& zstd) override {
    const Eigen::Index n = excitation_.size();
    for (Eigen::Index i = 0; i < n; ++i) {
      observer::State& e = est_[static_cast<std::size_t>(i)];
      const Vec3 xi = observer::feature(p_.projection, f.s.segment<2>(2 * i));
      if (!started_ || f.k == 0) {
        e.xi = xi;  // the prior: every point at depth prior_depth
        e.chi = xi.z() / p_.prior_depth[i];
        observer::clamp(e, p_.z_min, p_.z_max);
        excitation_[i] = 0;
        tau_[i] = 0;
      } else if (!f.is_seen(i)) {  // hidden: the state carried by the known motion, no correction
        observer::predict(p_.projection, f.cMc_prev, e);
        observer::clamp(e, p_.z_min, p_.z_max);
        excitation_[i] = 0;
      } else {
        observer::step(p_.projection, p_.gains, f.cMc_prev, f.v_prev, dt_, xi, p_.z_min, p_.z_max, e);
        excitation_[i] = observer::excitation(p_.projection, xi, f.v_prev);
        const double sigma = std::sqrt(excitation_[i]), c = observer::parallel_gain(p_.gains, sigma);
        tau_[i] += 0.5 * (c - std::sqrt(std::max(0.0, c * c - 4 * p_.gains.alpha * sigma * sigma))) * dt_;
      }
      zhat[i] = observer::depth(e);
      zstd[i] = std::numeric_limits<double>::quiet_NaN();  // deterministic: no uncertainty
      // At a bound of [min_depth, max_depth] to rounding: the clamp, not the observer, set it.
      clamped_ += zhat[i] <= p_.z_min * (1 + 1e-12) || zhat[i] >= p_.z_max * (1 - 1e-12);
    }
    started_ = true;
  }

  long long clamped_estimates() const override { return clamped_; }

  std::span<const std::string_view> extra_columns() const override {
    static constexpr std::string_view cols[] = {"excitation"};
    return cols;
  }
  void extra_values(Eigen::Ref<MatX> out) const override { out.row(0) = excitation_.transpose(); }

 private:
  ObserverParams p_;
  long long clamped_ = 0;
  double dt_;
  std::vector<observer::State> est_;
  VecX excitation_;
  VecX tau_;  // integrated convergence rate of each point's error
  bool started_ = false;
};

const config::Fields<ObserverParams>& fields() {
  using F = config::Fields<ObserverParams>;
  using P = ObserverParams;
  using config::above;
  static const F f{
      F::choice("projection", &P::projection, "\"planar\"",
                "planar: xi = (x, y), chi = 1/Z (De Luca et al. 2008); spherical: xi = X/|X|, chi = 1/|X| (Spica et al. "
                "2014).",
                {{"planar", observer::Projection::planar}, {"spherical", observer::Projection::spherical}}),
      F::per_point("prior_depth", &P::prior_depth, "1",
                   "Initial depth of the points at the first frame, m: one for all, or one per point.", above(0)),
      F::number("alpha", config::via(&P::gains, &observer::Gains::alpha), "500",
                "Gain alpha of the chi update (1/m^2): the error converges at the rate sqrt(alpha) |Omega|.", above(0)),
      F::choice("gain_rule", config::via(&P::gains, &observer::Gains::critical), "\"critical\"",
                "H = c I with c = max(2 sqrt(alpha) |Omega|, h) (critical: critical damping, Spica & Robuffo Giordano "
                "2013) or c = h (fixed).",
                {{"critical", true}, {"fixed", false}}),
      F::number("h", config::via(&P::gains, &observer::Gains::h), "1",
                "Fixed innovation gain (1/s): H = h I for gain_rule fixed, the floor of the critical gain otherwise.",
                above(0)),
      F::number("min_depth", &P::z_min, "0.01", "The estimated depth is clamped to [min_depth, max_depth], m.", above(0)),
      F::number("max_depth", &P::z_max, "100", "Upper end of the clamp of the estimated depth, m.", above(0)),
  };
  return f;
}

config::KeyTable keys() { return fields().table(); }

EstimatorFactory parse(config::ObjectReader& r) {
  ObserverParams p;
  fields().read(r, p);
  if (!(p.z_max > p.z_min))
    r.diag().error(r.path_of("max_depth"),
                   fmt::format("expected max_depth > min_depth = {}, found {}", p.z_min, p.z_max));
  return [p](const EstimatorSetup& s) { return std::make_unique<Observer>(p, s); };
}

}  // namespace

namespace estimators {
extern const EstimatorInfo observer{"observer",
                                    "nonlinear observer of each point's inverse depth from the known twist "
                                    "(De Luca et al. 2008, Spica & Robuffo Giordano 2013)",
                                    keys, parse};
}
}  // namespace ibvs
