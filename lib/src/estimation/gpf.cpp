// estimator "gpf": the Gaussian particle filter of the seed paper, section 4.
// Each point has a Gaussian belief N(mean, cov) in the current camera frame:
// initialized by back-projection at a prior depth (eq. 9), moved by the
// commanded camera motion (eq. 10, plus process noise Q), then updated from
// M samples of the moved belief weighted by the pixel likelihood of the new
// measurement (eqs. 11-13). All particle buffers are sized at construction;
// estimate() allocates nothing and draws only from the trial's Rng.
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <Eigen/Cholesky>

#include "ibvs/estimation/registry.hpp"
#include "gpf_kernels.hpp"
#include "ibvs/random/ziggurat.hpp"
#include "point_filter.hpp"

namespace ibvs {
namespace {

using namespace point_model;
using Arr = Eigen::ArrayXd;

struct GpfParams {
  FilterCommon common;
  Eigen::Index particles = 200;
  bool argmax = false;          // estimate: "argmax" (eq. 11 literally) or "mean"
  bool control_sample = false;  // control_depth: "sample" or "mean"
  bool sequential = false;      // init: "sequential" (paper 4.1) or "all"
  bool robust = false;          // likelihood: "robust" (Gaussian + uniform) or "gaussian"
  double outlier_probability = 0.05;
  bool progressive = true;      // update: "progressive" (tempered stages) or "plain" (one stage, the paper's)
  double target_ess = 0.5;      // fraction of M each progressive stage keeps
  int max_stages = 30;
  bool matched = true;          // sampling: "matched" (normals whitened to mean 0, covariance I) or "iid"
};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kNegInf = -std::numeric_limits<double>::infinity();

class Gpf final : public DepthEstimator {
 public:
  Gpf(const GpfParams& p, const EstimatorSetup& s)
      : p_(p),
        cam_(s.camera),
        dt_(s.dt),
        sigma_px_(pixel_sigma(p.common, s)),
        Sigma_s_(feature_cov(s.camera, sigma_px_)),
        q_(process_sigma(p.common, s)),
        belief_(static_cast<std::size_t>(s.n_points)),
        active_(static_cast<std::size_t>(s.n_points), 0),
        ess_(s.n_points),
        stages_(s.n_points),
        normals_(3 * p.particles),
        d0_(p.particles), d1_(p.particles), d2_(p.particles),
        lw_(p.particles), w_(p.particles) {
    // Robust likelihood (log): log((1 - eps) N(r; 0, sigma^2 I) + eps / (W H)), r in pixels.
    const double eps = p.outlier_probability;
    log_gauss0_ = std::log(1 - eps) - std::log(2 * std::numbers::pi * sigma_px_ * sigma_px_);
    log_uniform_ = std::log(eps) - std::log(double(cam_.width) * double(cam_.height));
  }

  bool draws_random() const override { return true; }  // the particles

  void reset() override {
    started_ = false;
    ess_.setConstant(kNaN);
    stages_.setConstant(kNaN);
  }

  void estimate(const Frame& f, Rng& rng, VecX& zhat, VecX& zstd) override {
    const Eigen::Index n = ess_.size();
    ess_.setConstant(kNaN);
    stages_.setConstant(kNaN);
    if (!started_ || f.k == 0) {
      // First frame: back-project every point at the prior (eq. 9); the same
      // measurement must not be used again as an update.
      for (Eigen::Index i = 0; i < n; ++i) {
        belief_[ui(i)] = prior_belief(p_.common, i, f.s.segment<2>(2 * i), Sigma_s_);
        active_[ui(i)] = !p_.sequential || i == 0;
      }
      started_ = true;
    } else {
      for (Eigen::Index i = 0; i < n; ++i) {
        if (!active_[ui(i)]) continue;
        Gaussian3& g = belief_[ui(i)];
        predict(p_.common.param, f.cMc_prev, dt_, q_[0], q_[1], g);
        if (!in_front(p_.common.param, g.mean)) {
          // The motion carried the belief's mean behind the camera while the point is seen: the belief
          // (a prior never corrected, crossed by a large motion) is void. Start it again from the prior
          // (a hidden point waits for its next image).
          if (f.is_seen(i)) g = prior_belief(p_.common, i, f.s.segment<2>(2 * i), Sigma_s_);
          continue;
        }
        keep_spd(p_.common.param, g.cov, Mat3::Identity() * 1e-6);
        if (f.is_seen(i)) update(g, f.s.segment<2>(2 * i), rng, ess_[i], stages_[i]);  // hidden: predicted only
      }
      if (p_.sequential) {
        // Paper 4.1: point k starts at iteration k from the first point's estimate;
        // until then the waiting points ride on it too.
        const double Z0 = depth(p_.common.param, belief_[0].mean);
        for (Eigen::Index i = 1; i < n; ++i) {
          if (active_[ui(i)] || !f.is_seen(i)) continue;
          belief_[ui(i)] = prior_belief(p_.common, i, f.s.segment<2>(2 * i), Sigma_s_, Z0);
          if (i <= f.k) active_[ui(i)] = 1;
        }
      }
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      const Gaussian3& g = belief_[ui(i)];
      zhat[i] = p_.control_sample ? sample_depth(g, rng) : depth(p_.common.param, g.mean);
      zstd[i] = depth_sigma(p_.common.param, g);
    }
  }

  std::span<const std::string_view> extra_columns() const override {
    static constexpr std::string_view cols[] = {"ess", "stages"};
    return cols;
  }
  void extra_values(Eigen::Ref<MatX> out) const override {
    out.row(0) = ess_.transpose();
    out.row(1) = stages_.transpose();
  }

 private:
  static std::size_t ui(Eigen::Index i) { return static_cast<std::size_t>(i); }

  /// Eqs. (11)-(13) as a progressive correction (Oudjane & Musso 2000; the
  /// tempering of Neal 2001 / Del Moral et al. 2006): the likelihood l is applied
  /// as l^a1 ... l^aK with a1 + ... + aK = 1, each stage a Gaussian-particle update
  /// (samples of the current Gaussian, weighted by l^ak, moments refit). Each ak is
  /// the largest exponent left whose ESS is >= target_ess M, so no stage collapses
  /// onto a few samples; K = 1 when the plain update is already healthy. Exact in
  /// the linear-Gaussian limit: N(m, P) l^a1 ... l^aK = N(m, P) l. update "plain"
  /// is one stage, the paper's update.
  /// A stage is two passes over the particles (gpf_kernels.hpp): draw + move +
  /// likelihood, then weights + every weighted sum (plus ESS-only passes while
  /// the exponent is bisected).
  void update(Gaussian3& g, const Vec2& s, Rng& rng, double& ess, double& stages) {
    const Eigen::Index M = p_.particles;
    const double target = p_.target_ess * double(M);
    double left = 1;  // exponent of the likelihood still to apply
    int k = 0;
    while (left > 0) {
      ++k;
      const Eigen::LLT<Mat3> llt(g.cov);
      if (llt.info() != Eigen::Success) return;  // keep_spd makes this unreachable
      long best = 0;
      Vec3 base;
      const double mx = sample(llt.matrixL(), g.mean, s, rng, best, base);
      if (!std::isfinite(mx)) {  // every sample behind the camera: keep the belief
        ess = 0;
        break;
      }
      g.mean = base;  // refit adds the weighted mean of the deviations
      // lw_ - mx <= 0: in log space, so tiny likelihoods do not give 0/0.
      gpf_kernels::Moments mo;
      const bool last = !p_.progressive || k >= p_.max_stages;
      // eq. (13) unnormalized, tempered by a; the first try is the whole exponent left
      K_.weights_moments(lw_.data(), d0_.data(), d1_.data(), d2_.data(), M, mx, left, w_.data(), &mo);
      double a = left;
      if (!last && mo.W * mo.W / mo.W2 < target) {
        a = exponent(left, target, mx);
        K_.weights_moments(lw_.data(), d0_.data(), d1_.data(), d2_.data(), M, mx, a, w_.data(), &mo);
      }
      ess = mo.W * mo.W / mo.W2;
      left = a < left ? left - a : 0;
      // Eq. (11) literally (argmax) only on the last stage: earlier ones are the tempering's own.
      refit(g, mo, p_.argmax && left == 0 ? Eigen::Index(best) : -1);
    }
    stages = k;
  }

  /// The largest a in (0, left) with ESS(l^a) >= target (ESS(l^left) is known to be
  /// below), by bisection in log2(a) (ESS falls as a grows); lw_ - mx is log l - max.
  double exponent(double left, double target, double mx) {
    double lo = std::log2(left) - 40, hi = std::log2(left);
    for (int i = 0; i < 12; ++i) {
      const double mid = 0.5 * (lo + hi);
      (ess_at(std::exp2(mid), mx) >= target ? lo : hi) = mid;
    }
    return std::exp2(lo);
  }

  double ess_at(double a, double mx) {
    double W = 0, W2 = 0;
    K_.weights(lw_.data(), p_.particles, mx, a, w_.data(), &W, &W2);
    return W * W / W2;
  }

  /// M samples of N(m0, L0 L0^T), kept as deviations d = L n from a base point, so the
  /// moments below are sums of small numbers (no cancellation, no centring pass);
  /// the samples are base + d (base = m0 for iid draws, m0 - L mu once matched);
  /// lw_ = log-likelihood of s for them (-inf behind the camera).
  /// Returns max lw_ and its first index in best.
  double sample(const Mat3& L0, const Vec3& m0, const Vec2& s, Rng& rng, long& best, Vec3& base) {
    const Eigen::Index M = p_.particles;
    // The normals' stream is keyed by two words of the trial's Rng (docs/gpf-kernels.md).
    const std::uint64_t k0 = rng.bits();
    const std::uint64_t k1 = rng.bits();
    K_.normals(k0, k1, normals_.data(), 3 * M);
    Mat3 L = L0;
    Vec3 m = m0;
    if (p_.matched && M > 3) match(L, m);
    base = m;
    const gpf_kernels::Sample q{L(0, 0), L(1, 0), L(1, 1), L(2, 0), L(2, 1), L(2, 2), m[0], m[1], m[2],
                                s.x(),   s.y(),   cam_.fx / sigma_px_, cam_.fy / sigma_px_, kMinDepth};
    const bool cart = p_.common.param == Param::cartesian;
    const double mx = (cart ? K_.sample_cartesian : K_.sample_inverse_depth)(
        q, normals_.data(), M, d0_.data(), d1_.data(), d2_.data(), lw_.data(), &best);
    if (!p_.robust) return mx;
    // log((1 - eps) N + eps U) = max(a, b) + log1p(exp(-|a - b|)), a Gaussian, b uniform.
    const double b = log_uniform_;
    for (Eigen::Index j = 0; j < M; ++j) {
      if (lw_[j] == kNegInf) continue;
      const double a = log_gauss0_ + lw_[j];
      lw_[j] = a > b ? a + std::log1p(std::exp(b - a)) : b + std::log1p(std::exp(a - b));
    }
    return lw_.maxCoeff(&best);
  }

  /// Moment matching (sampling "matched"): with mu and C C^T the sample mean and
  /// covariance of the normals, the samples m - L C^-1 mu + L C^-1 n have exactly
  /// the belief's mean m and covariance L L^T, so a stage that learns nothing
  /// leaves the belief as it was. L <- L C^-1 (lower triangular still), m <- m - L mu.
  void match(Mat3& L, Vec3& m) const {
    const Eigen::Index M = p_.particles;
    double r[9];  // sums of a, b, c, then aa, bb, cc, ab, ac, bc (gpf_kernels.hpp)
    K_.normal_sums(normals_.data(), M, r);
    const double iM = 1.0 / double(M);
    const Vec3 mu(r[0] * iM, r[1] * iM, r[2] * iM);
    Mat3 S;
    S << r[3], r[6], r[7],  //
        r[6], r[4], r[8],   //
        r[7], r[8], r[5];
    S = S * iM - mu * mu.transpose();
    const Eigen::LLT<Mat3> llt(S);
    if (llt.info() != Eigen::Success) return;  // degenerate draw (M tiny): use it as it is
    L = (L * llt.matrixL().solve(Mat3::Identity())).triangularView<Eigen::Lower>();
    m -= L * mu;
  }

  /// The weighted moments (mo, sum W) as the new belief: mean + the weighted mean,
  /// or + sample `best` (eq. 11); eq. (12) about it.
  void refit(Gaussian3& g, const gpf_kernels::Moments& mo, Eigen::Index best) {
    const double iW = 1.0 / mo.W;
    const Vec3 mu(mo.s0 * iW, mo.s1 * iW, mo.s2 * iW);
    Mat3 C;
    C(0, 0) = mo.s00 * iW;
    C(1, 1) = mo.s11 * iW;
    C(2, 2) = mo.s22 * iW;
    C(0, 1) = C(1, 0) = mo.s01 * iW;
    C(0, 2) = C(2, 0) = mo.s02 * iW;
    C(1, 2) = C(2, 1) = mo.s12 * iW;
    // Eq. (12) about the new mean c: sum w (d - c)(d - c)^T = C - mu c^T - c mu^T + c c^T.
    const Vec3 c = best >= 0 ? Vec3(d0_[best], d1_[best], d2_[best])  // eq. (11): the most likely sample
                             : mu;                                      // Kotecha & Djuric's GPF
    C += -mu * c.transpose() - c * mu.transpose() + c * c.transpose();
    if (p_.matched) {
      // With matched draws a stage's Monte Carlo error is about e = 1/ESS - 1/M (zero for
      // even weights): e C in the weighted mean, e C lost again by the covariance about
      // that mean, and a relative variance 2 e of C itself (which biases 1/C up). The
      // belief counts the sum, so that its NEES stays near its degrees of freedom
      // (docs/consistency.md; the unit test measures the one-step NEES).
      const double ess = mo.W * mo.W / mo.W2;
      C *= 1 + 4 * std::max(0.0, 1 / ess - 1 / double(p_.particles));
    }
    keep_spd(p_.common.param, C, g.cov);
    g.mean += c;
    g.cov = C;
  }

  /// The paper's "usually": a depth drawn from the belief (the mean if the draw is behind the camera).
  double sample_depth(const Gaussian3& g, Rng& rng) const {
    const Eigen::LLT<Mat3> llt(g.cov);
    Vec3 z;
    for (int a = 0; a < 3; ++a) z[a] = ziggurat::normal(rng);  // in order: argument order is unspecified
    const Vec3 x = g.mean + Mat3(llt.matrixL()) * z;
    return in_front(p_.common.param, x) ? depth(p_.common.param, x) : depth(p_.common.param, g.mean);
  }

  GpfParams p_;
  Pinhole cam_;
  double dt_;
  double sigma_px_;
  Mat2 Sigma_s_;
  Vec2 q_;  // assumed twist noise: m/s, rad/s
  double log_gauss0_ = 0, log_uniform_ = 0;
  std::vector<Gaussian3> belief_;
  std::vector<char> active_;
  VecX ess_, stages_;
  Arr normals_, d0_, d1_, d2_, lw_, w_;  // structure of arrays: 3 M normals, then M each
  const gpf_kernels::Table& K_ = gpf_kernels::dispatch();  // the best instruction set of this CPU
  bool started_ = false;
};

const config::Fields<GpfParams>& fields() {
  using F = config::Fields<GpfParams>;
  using P = GpfParams;
  using config::within;
  static const F f{
      {
          F::integer("particles", &P::particles, "200", "Samples M drawn per point and iteration.", within(1, 1e7)),
          F::choice("estimate", &P::argmax, "\"mean\"",
                    "New mean: the weighted mean of the samples (Kotecha & Djuric's GPF), or argmax, the highest-weight "
                    "sample (paper eq. 11 literally; it wanders).",
                    {{"mean", false}, {"argmax", true}}),
          F::choice("control_depth", &P::control_sample, "\"mean\"",
                    "Depth handed to the controller: the belief's mean, or a sample drawn from it (the paper's \"usually\").",
                    {{"mean", false}, {"sample", true}}),
          F::choice("init", &P::sequential, "\"all\"",
                    "all: every point starts at the prior; sequential: point k starts at iteration k from point 0's "
                    "estimate (paper 4.1).",
                    {{"all", false}, {"sequential", true}}),
          F::choice("likelihood", &P::robust, "\"gaussian\"",
                    "gaussian; or robust: (1 - outlier_probability) Gaussian + outlier_probability uniform over the image.",
                    {{"gaussian", false}, {"robust", true}}),
          F::number("outlier_probability", &P::outlier_probability, "0.05",
                    "Weight of the uniform part of the robust likelihood.", config::within_open(0, 1, true, true)),
          F::choice("update", &P::progressive, "\"progressive\"",
                    "progressive: the likelihood applied in tempered stages l^a1 ... l^aK (sum 1), each keeping an ESS >= "
                    "target_ess M (robust to a bad prior and large motions); plain: one stage, the paper's eqs. 11-13.",
                    {{"progressive", true}, {"plain", false}}),
          F::number("target_ess", &P::target_ess, "0.5",
                    "Progressive update: ESS each stage keeps, as a fraction of particles.",
                    config::within_open(0, 1, true, true)),
          F::integer("max_stages", &P::max_stages, "30",
                     "Progressive update: most stages per point and iteration (the last takes the exponent left).",
                     within(1, 1000)),
          F::choice("sampling", &P::matched, "\"matched\"",
                    "matched: every draw of normals is shifted and whitened to mean 0 and covariance I, and the refit "
                    "covariance counts the stage's Monte Carlo error, so the reported sigma is consistent "
                    "(docs/consistency.md); iid: plain draws and eq. 12 as printed (the paper's: its covariance shrinks "
                    "by sampling noise alone: mean NEES 4-450 on the scenes of docs/consistency.md).",
                    {{"matched", true}, {"iid", false}}),
      },
      common_fields().table()};
  return f;
}

config::KeyTable keys() { return fields().table(); }

EstimatorFactory parse(config::ObjectReader& r) {
  GpfParams p;
  fields().read(r, p);
  p.common = parse_common(r);
  return [p](const EstimatorSetup& s) { return std::make_unique<Gpf>(p, s); };
}

/// normals_ (3 M) and d0_, d1_, d2_, lw_, w_ (M each): 8 doubles per particle;
/// per point a Gaussian3 and a few scalars.
std::uint64_t state_bytes(const nlohmann::json& block, Eigen::Index n) {
  const auto it = block.find("particles");
  const double M = it != block.end() && it->is_number() ? it->get<double>()
                                                        : std::stod(config::find_key(keys(), "particles")->default_json);
  return static_cast<std::uint64_t>(8 * sizeof(double) * std::max(M, 0.0)) +
         static_cast<std::uint64_t>(n) * (sizeof(Gaussian3) + 4 * sizeof(double));
}

}  // namespace

namespace estimators {
extern const EstimatorInfo gpf{"gpf", "Gaussian particle filter per point (the seed paper, section 4)", keys, parse,
                               state_bytes};
}
}  // namespace ibvs
