#pragma once
// One IBVS trial: the config is the immutable model, the Workspace holds every
// buffer (one per thread, reused across trials), and Trial steps the loop one
// iteration at a time so that a batch runner, a live view or a test can drive it.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "ibvs/scenario/config.hpp"
#include "ibvs/control/pinv.hpp"
#include "ibvs/estimation/depth_estimator.hpp"
#include "ibvs/random/rng.hpp"

namespace ibvs {

enum class Status { running, converged, max_iterations, feature_lost, diverged, interrupted };
std::string_view to_string(Status s);

/// What makes one trial differ from another: its object, its start and its
/// random stream. The nominal setup is the config's own.
struct TrialSetup {
  Points3 points;  // object frame
  SE3 cMo;         // initial pose
  SE3 cdMo;        // desired pose
  std::uint64_t trial = 0;
  Pinhole believed;  // the intrinsics the controller converts pixels with
  int measurement_delay = 0;  // frames (control.measurement_delay, or drawn per trial)
  int command_delay = 0;      // frames (control.command_delay, or drawn)
  double quantization_px = 0;  // detector resolution (noise.quantization_px, or drawn)
  double loss_probability = 0;  // per-frame loss of a point (occlusion.loss_probability, or drawn)
  double kud = 0;               // the lens's radial distortion (camera.kud, or drawn)
  SE3 hand_eye;                 // cMc', the frame the twist moves (/hand_eye_error, or drawn)
  bool hand_eye_error = false;  // apply hand_eye (false: it is the identity, and skipped)

  static TrialSetup nominal(const Config& c, std::uint64_t trial = 0) {
    return {c.points,  c.cMo, c.cdMo, trial, c.believed_camera, c.control.measurement_delay, c.control.command_delay,
            c.noise.quantization_px, c.occlusion.loss_probability, c.camera.kud, c.hand_eye, c.hand_eye_error};
  }
};

/// Every buffer a trial needs, sized once for the config's point count and feature family.
struct Workspace {
  explicit Workspace(const Config& c);

  Eigen::Index n;
  const FeatureSet& features;  // the config's family (the config owns it)
  bool cartesian;              // features.cartesian_points(): the loop's closed-form path
  Eigen::Index m;              // rows of the feature vector (2n for points)
  Points3 X_c;       // points in the camera frame
  VecX s_true, z;    // true image points and depths
  VecX uv;           // measured pixels (u0, v0, u1, v1, ...)
  VecX s, e;         // measured image points; the servo's error (s - s* for points, f - f* else)
  VecX s_star, z_star;  // image points and depths at the goal
  VecX f, f_star;       // the family's features and their goal (empty for Cartesian points: s is f)
  SE3 cdMc;             // measured camera pose in the goal frame (families that read a pose)
  std::unique_ptr<FeatureWork> fwork;
  /// What the controller will see of a frame under a measurement delay: one
  /// slot per frame in flight (the largest delay of the config + 1, none without).
  struct PastFrame {
    VecX s, s_true, z, e;
    std::vector<unsigned char> seen;
    int hidden = 0;
    double e_norm = 0, e_norm_px = 0, e_true_px = 0;
    SE3 cdMc, cMc_prev;
    Twist v_prev = Twist::Zero();
  };
  std::vector<PastFrame> in_flight;
  std::vector<Twist> commands;  // the twists not yet executed (the largest command delay + 1 slots)
  std::vector<unsigned char> seen;  // per point, 0 while /occlusion hides it (empty without occlusion)
  std::vector<unsigned char> lost;  // per point, the loss chain's state (hidden by it when 1)
  VecX zhat, zstd;   // estimator output
  VecX depth_err;    // 100 |zhat - z| / z per point, of the last row emitted
  VecX unc;          // estimator's relative uncertainties (active estimation)
  MatX6 L, L_star, L_mean;
  MatX extras;       // estimator's extra columns x points
  PinvSolver pinv;
  std::unique_ptr<DepthEstimator> estimator;
};

class Trial;

/// Receives each trace row (the state at the start of iteration k and the
/// velocity computed from it).
class TraceSink {
 public:
  virtual ~TraceSink() = default;
  virtual void row(const Trial& t) = 0;
};

struct TrialResult;

class Trial {
 public:
  /// Holds c, ws and setup by reference: they must outlive the trial.
  Trial(const Config& c, Workspace& ws, const TrialSetup& setup);
  Trial(const Config&&, Workspace&, const TrialSetup&) = delete;
  Trial(const Config&, Workspace&, const TrialSetup&&) = delete;

  /// One iteration: measure, estimate, compute v, emit the row, then stop or move.
  /// Returns the status after it (running while the trial goes on).
  Status step(TraceSink* sink = nullptr);
  /// Stops a running trial as interrupted (rows so far stay valid).
  void interrupt() {
    if (status_ == Status::running) status_ = Status::interrupted, reason_ = "interrupted";
  }

  Status status() const { return status_; }
  const std::string& reason() const { return reason_; }
  int k() const { return k_; }
  int rows() const { return rows_; }
  double time() const { return k_ * cfg_.control.dt; }
  double error_norm() const { return e_norm_; }
  double error_norm_px() const { return e_norm_px_; }
  /// ||s_true - s*|| in pixels: the feature error without pixel noise, the
  /// servo's real accuracy (the measured error cannot fall below the noise).
  double true_error_norm_px() const { return e_true_px_; }
  double gain() const { return gain_; }
  /// min_i |Omega_i(v)|^2 of the commanded twist: the depth excitation (m^2/s^2,
  /// control/active_estimation.hpp); |z| the null-space (active) part of v.
  /// Computed on demand from this row's s and v, so only traces pay for it.
  double excitation() const;
  double null_velocity_norm() const { return null_norm_; }
  /// cond_2 of the interaction matrix the control law used at this iteration
  /// (L, L* or their mean, by control.interaction); NaN before the first one.
  /// Computed on demand (a 6x6 eigenvalue problem), so only traces pay for it.
  double interaction_condition() const;
  /// L_hat the control law used at this iteration (the workspace's L, L* or
  /// their mean; L* before the first). With control.interaction "current" the
  /// law solves from the points (PinvSolver::solve_points) and L is formed here,
  /// on demand, from this row's s and depths.
  const MatX6& interaction_used() const;
  const Twist& velocity() const { return v_; }
  const SE3& cMo() const { return cMo_; }
  const Config& config() const { return cfg_; }
  const Workspace& workspace() const { return ws_; }
  const TrialSetup& setup() const { return setup_; }
  double path_length() const { return path_; }

  /// The errors of the last row emitted (a stop before a row leaves them as they were).
  struct RowSummary {
    double error_norm = 0, error_norm_px = 0, true_error_norm_px = 0;
    std::pair<double, double> depth_error_pct{0, 0};
  };
  const RowSummary& last_row() const { return last_; }
  /// What the trial came to so far (its verdict once status() is not running).
  TrialResult result() const;

 private:
  bool measure();
  /// X_c, z, s_true and the pixels of every point at cMo_ (through the lens when Lens);
  /// false, the trial failed, when one is behind the camera or outside the image.
  template <bool Lens>
  bool project_points();
  /// measure()'s end for a family other than Cartesian points: s and the pixel errors.
  [[gnu::noinline]] bool measure_features();
  /// measure()'s end when the believed camera undistorts (kdu): s read through its model.
  [[gnu::noinline]] bool read_undistorted();
  /// /occlusion: which points this frame hides (the loss chain, the region); their
  /// pixels and s become NaN, their rows of e zero, and ||e|| that of the seen ones.
  [[gnu::noinline]] void hide_points();
  /// L_hat and Le = pinv(L_hat) e with the hidden points' rows zero (the least
  /// squares of the seen points alone); with fewer than 3 seen, Le = 0: the camera holds still.
  [[gnu::noinline]] const MatX6* solve_seen(Vec6& Le);
  /// The family's s, e = s - s* and ||e||, L_hat by control.interaction, and Le = pinv(L_hat) e.
  [[gnu::noinline]] const MatX6* solve_features(Vec6& Le);
  /// The measured pose cdMc (pose-based families): the simulation's, times the configured noise.
  void measure_pose();
  /// Under a measurement delay d: keeps this frame, and puts frame k - d in its place in the
  /// workspace. False while k < d (no image has reached the controller yet).
  [[gnu::noinline]] bool delay_measurement();
  /// The row of an iteration before the first image arrives: v = 0, no estimate.
  [[gnu::noinline]] Status wait_row(TraceSink* sink);
  /// v_exec: the twist computed command_delay frames ago (zero before), when there is a delay.
  [[gnu::noinline]] void command_delay(Twist& v_exec);
  /// v_exec moved into the camera frame by the hand-eye error, when there is one.
  [[gnu::noinline]] void hand_eye(Twist& v_exec) const;
  /// The workspace's depth_err (100 |zhat - z| / z per point) for this row, and their mean and max.
  std::pair<double, double> update_depth_errors();
  /// v_ from the large projection law plus the active term, Le = pinv(L_hat) e; returns the gain.
  double large_projection(const MatX6& L_hat, const Vec6& Le);
  void fail(Status s, std::string why) { status_ = s, reason_ = std::move(why); }

  const Config& cfg_;
  Workspace& ws_;
  const TrialSetup& setup_;
  Rng rng_;
  SE3 cMo_;
  SE3 cMc_prev_;
  Twist v_ = Twist::Zero();
  Twist v_prev_ = Twist::Zero();
  int k_ = 0;
  int rows_ = 0;
  double e_norm_ = 0, e_norm_px_ = 0, e_true_px_ = 0, e0_ = 0, gain_ = 0, path_ = 0;
  double null_norm_ = 0;
  const MatX6* L_used_ = nullptr;     // the workspace matrix the law read at this iteration
  mutable bool L_pending_ = false;    // L_used_ is ws_.L, not formed yet
  Twist active_dir_ = Twist::Zero();  // keeps the active direction's sign across iterations
  bool miscalibrated_ = false;        // the controller reads pixels otherwise than the true pinhole
  bool undistorting_ = false;         // ... through a distortion model (believed kdu)
  bool occluding_ = false;            // /occlusion is on
  Rng occlusion_rng_;                 // the loss chain's own stream: the noise is that of a run without it
  int hidden_now_ = 0;                // points hidden in the frame the controller uses
  long long hidden_point_frames_ = 0;  // (point, row) pairs hidden so far
  int blind_rows_ = 0;                // rows with fewer than 3 points seen: the camera held still
  bool command_errors_ = false;       // a command delay or a hand-eye error: the robot does not execute v_ as is
  RowSummary last_;
  Status status_ = Status::running;
  std::string reason_;
  Pinhole camera_;  // the true camera of this trial: cfg_.camera with the setup's lens (kud)
};

struct TrialResult {
  Status status = Status::running;
  std::string reason;
  int iterations = 0;  // k of the last row: camera motions before it
  int rows = 0;
  double final_error_norm = 0, final_error_norm_px = 0;
  double final_true_error_norm_px = 0;  // without pixel noise
  double depth_error_pct_mean = 0, depth_error_pct_max = 0;
  double path_length = 0;  // camera translation travelled, m
  long long hidden_point_frames = 0;  // /occlusion: (point, row) pairs hidden
  int blind_rows = 0;                 // /occlusion: rows with fewer than 3 points seen (camera held still)
};

/// Runs a trial to the end (or until *stop becomes true).
TrialResult run_trial(const Config& c, Workspace& ws, const TrialSetup& setup, TraceSink* sink = nullptr,
                      const std::atomic<bool>* stop = nullptr);

}  // namespace ibvs
