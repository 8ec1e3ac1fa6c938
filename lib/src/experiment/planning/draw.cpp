#include "ibvs/experiment/planning/draw.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "ibvs/config/points.hpp"
#include "ibvs/geometry/so3.hpp"

namespace ibvs::experiment {

bool possible_start(const Config& c, const Points3& P, const SE3& cMo, double margin, std::string* why) {
  const Pinhole& cam = c.camera;
  for (Eigen::Index i = 0; i < P.cols(); ++i) {
    const Vec3 X = cMo.act(P.col(i));
    if (!X.allFinite() || !cam.to_pixel(X.head<2>() / X.z()).allFinite()) {
      // Sigmas near the largest double overflow the perturbed pose: say so, not "Z = nan".
      const MonteCarloParams& m = c.monte_carlo;
      if (why)
        *why = fmt::format("point {} at the drawn pose overflows double arithmetic (X = [{:.4g}, {:.4g}, {:.4g}] m): "
                           "/monte_carlo sigmas too large (translation {:.4g}, {:.4g} m, rotation {:.4g}, {:.4g} rad, "
                           "point {:.4g} m)",
                           i, X.x(), X.y(), X.z(), m.initial_translation_sigma, m.desired_translation_sigma,
                           m.initial_rotation_sigma, m.desired_rotation_sigma, m.point_sigma);
      return false;
    }
    if (!(X.z() > kMinDepth)) {
      if (why) *why = fmt::format("point {} behind the camera (Z = {:.4g} m)", i, X.z());
      return false;
    }
    const Vec2 uv = cam.to_pixel_distorted(X.head<2>() / X.z());
    if (!(uv.x() >= margin && uv.x() <= cam.width - 1 - margin && uv.y() >= margin &&
          uv.y() <= cam.height - 1 - margin)) {
      if (why) *why = fmt::format("point {} at ({:.1f}, {:.1f}) px, outside the image{}", i, uv.x(), uv.y(),
                                  margin > 0 ? fmt::format(" less a {} px margin", margin) : "");
      return false;
    }
    if (c.occlusion.in_region(uv)) {  // the first image must show every point
      if (why) *why = fmt::format("point {} at ({:.1f}, {:.1f}) px, inside /occlusion/region", i, uv.x(), uv.y());
      return false;
    }
  }
  return true;
}

namespace {

/// t <- t + sigma_t n_t, R <- exp(sigma_r n_r) R; all six normals are drawn whatever the sigmas.
SE3 perturb(const SE3& M, double sigma_t, double sigma_r, Rng& rng) {
  Vec3 nt, nr;
  for (int a = 0; a < 3; ++a) nt[a] = rng.normal();
  for (int a = 0; a < 3; ++a) nr[a] = rng.normal();
  return {so3::exp(sigma_r * nr) * M.rotation(), M.translation() + sigma_t * nt};
}

}  // namespace

bool trials_can_differ(const Config& c, std::string* why) {
  const MonteCarloParams& m = c.monte_carlo;
  const NoiseParams& n = c.noise;
  const bool perturbed = m.initial_translation_sigma > 0 || m.initial_rotation_sigma > 0 ||
                         m.desired_translation_sigma > 0 || m.desired_rotation_sigma > 0 || m.point_sigma > 0 ||
                         m.calibration_focal_sigma > 0 || m.calibration_center_sigma > 0 ||
                         m.measurement_delay_max > c.control.measurement_delay ||
                         m.command_delay_max > c.control.command_delay ||
                         m.quantization_px_max > c.noise.quantization_px ||
                         m.loss_probability_max > c.occlusion.loss_probability || m.kud_sigma > 0 ||
                         m.hand_eye_translation_sigma > 0 || m.hand_eye_rotation_sigma > 0 ||
                         (c.point_generator.kind == PointGenerator::Kind::cloud && c.point_generator.resample);
  const bool noisy = n.pixel_sigma > 0 || n.velocity_sigma_v > 0 || n.velocity_sigma_w > 0 || n.outlier_probability > 0;
  const Workspace ws(c);  // the estimator as the trials build it
  const bool random_estimator = ws.estimator->draws_random();
  if (why)
    *why = fmt::format("no start perturbation in /monte_carlo (initial_/desired_ translation and rotation sigmas, "
                       "point_sigma, a resampled cloud), no noise in /noise (pixel_sigma, velocity_sigma, "
                       "outlier_probability) and estimator \"{}\" draws no random numbers",
                       c.estimator_type);
  return perturbed || noisy || random_estimator;
}

DrawnSetup draw_trial_setup(const Config& c, std::uint64_t k) {
  DrawnSetup out{TrialSetup::nominal(c, k)};
  const MonteCarloParams& m = c.monte_carlo;
  const bool resample = c.point_generator.kind == PointGenerator::Kind::cloud && c.point_generator.resample;
  if (!m.present && !resample) return out;

  Rng rng(c.seed, perturbation_stream(k));
  TrialSetup& s = out.setup;
  for (int attempt = 0;; ++attempt) {
    s.cMo = perturb(c.cMo, m.initial_translation_sigma, m.initial_rotation_sigma, rng);
    s.cdMo = perturb(c.cdMo, m.desired_translation_sigma, m.desired_rotation_sigma, rng);
    if (resample) cloud_points(c.point_generator.size, c.point_generator.center, rng, s.points);
    else s.points = c.points;
    for (Eigen::Index i = 0; i < s.points.cols(); ++i)
      for (int a = 0; a < 3; ++a) s.points(a, i) += m.point_sigma * rng.normal();

    if (possible_start(c, s.points, s.cMo, m.image_margin_px, &out.reason) &&
        possible_start(c, s.points, s.cdMo, m.image_margin_px, &out.reason)) {
      out.reason.clear();
      // After the start's draws, so a calibration sigma leaves every start as it was.
      if (m.calibration_focal_sigma > 0 || m.calibration_center_sigma > 0) {
        double n[4];
        for (double& x : n) x = rng.normal();
        Pinhole& b = s.believed;  // log-normal focal errors: always positive, about 1 + sigma n when small
        b.fx *= std::exp(m.calibration_focal_sigma * n[0]), b.fy *= std::exp(m.calibration_focal_sigma * n[1]);
        b.cx += m.calibration_center_sigma * n[2], b.cy += m.calibration_center_sigma * n[3];
      }
      // Then the delays and the detector's resolution, each only when its range is open.
      const auto draw_int = [&](int lo, int hi) {  // uniform on lo..hi
        return std::min(hi, lo + static_cast<int>(rng.uniform() * (hi - lo + 1)));
      };
      if (m.measurement_delay_max > c.control.measurement_delay)
        s.measurement_delay = draw_int(c.control.measurement_delay, m.measurement_delay_max);
      if (m.command_delay_max > c.control.command_delay)
        s.command_delay = draw_int(c.control.command_delay, m.command_delay_max);
      if (m.quantization_px_max > c.noise.quantization_px)
        s.quantization_px = rng.uniform(c.noise.quantization_px, m.quantization_px_max);
      // Then the loss rate, the lens (the start was checked with the nominal one) and the hand-eye error.
      if (m.loss_probability_max > c.occlusion.loss_probability)
        s.loss_probability = rng.uniform(c.occlusion.loss_probability, m.loss_probability_max);
      if (m.kud_sigma > 0) s.kud = c.camera.kud + m.kud_sigma * rng.normal();
      if (m.hand_eye_translation_sigma > 0 || m.hand_eye_rotation_sigma > 0) {
        s.hand_eye = perturb(c.hand_eye, m.hand_eye_translation_sigma, m.hand_eye_rotation_sigma, rng);
        s.hand_eye_error = true;
      }
      return out;
    }
    if (attempt >= m.max_redraws) {
      out.ok = false;
      out.reason = fmt::format("no possible start in {} draws (last: {})", attempt + 1, out.reason);
      return out;
    }
    ++out.redraws;
  }
}

TrialSetup trial_setup(const Config& c, std::uint64_t k) {
  DrawnSetup d = draw_trial_setup(c, k);
  if (!d.ok) throw std::runtime_error(fmt::format("trial {}: {}", k, d.reason));
  return std::move(d.setup);
}

}  // namespace ibvs::experiment
