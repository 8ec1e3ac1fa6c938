#pragma once
// Trial k of a Monte Carlo study: its perturbed start, drawn before the trial
// runs. Streams (PCG64 with seed = the config's seed):
//   (seed, k)                    the in-trial stream (pixel noise, estimator draws), used by Trial;
//   (seed, perturbation_stream(k)) = (seed, k + 2^63)  the start of trial k (poses, points, redraws);
//   (seed, kNominalStream) = (seed, 2^64 - 1)  the nominal cloud of a cloud generator.
// Trial indices stay below 2^63, so the three families never share a stream,
// and both streams of trial k depend on (seed, k) alone: `ibvs run --trial K`
// redraws exactly the start and the noise of trial K of `ibvs mc`.
#include <cstdint>
#include <string>

#include "ibvs/config/points.hpp"  // kNominalStream
#include "ibvs/scenario/config.hpp"
#include "ibvs/sim/trial.hpp"

namespace ibvs::experiment {

inline constexpr std::uint64_t kPerturbationBit = std::uint64_t(1) << 63;
inline constexpr std::uint64_t kMaxTrialIndex = kPerturbationBit - 2;

constexpr std::uint64_t perturbation_stream(std::uint64_t k) { return k | kPerturbationBit; }

struct DrawnSetup {
  TrialSetup setup;
  int redraws = 0;     // impossible starts drawn and thrown away
  bool ok = true;      // false: no possible start within max_redraws
  std::string reason;  // why the last start drawn was impossible
};

/// Every point in front of the camera and at least margin_px inside the image
/// at pose cMo; otherwise false with the reason.
bool possible_start(const Config& c, const Points3& P, const SE3& cMo, double margin_px, std::string* why);

/// Whether two trials of c can differ at all: some start perturbation of
/// /monte_carlo, a cloud drawn per trial, image or actuation noise, outliers,
/// or an estimator that draws random numbers. Otherwise every trial of
/// `ibvs mc` repeats trial 0, and it says so. `why` lists what was looked at.
bool trials_can_differ(const Config& c, std::string* why = nullptr);

/// Trial k's setup. Draw order per attempt (always all of it, so that cells
/// of a sweep with different sigmas share the same underlying normals):
/// initial pose (dt: 3 normals, dtheta: 3 normals), desired pose (3 + 3),
/// a resampled cloud (3 uniforms per point), point noise (3 normals per point);
/// then, once a start is possible and only where configured, the believed
/// camera (4 normals), the measurement delay, the command delay and the
/// quantization (a uniform each).
/// Translation: t <- t + sigma_t n; rotation: R <- exp(sigma_r n) R (a turn about
/// the camera axes through the object origin, so the object stays where it was).
/// Without a monte_carlo block and a resampled cloud nothing is drawn: the nominal setup.
DrawnSetup draw_trial_setup(const Config& c, std::uint64_t k);

/// draw_trial_setup(c, k).setup; throws std::runtime_error when no possible start was found.
TrialSetup trial_setup(const Config& c, std::uint64_t k);

}  // namespace ibvs::experiment
