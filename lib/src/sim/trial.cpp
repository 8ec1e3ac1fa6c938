#include "ibvs/sim/trial.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include "ibvs/random/ziggurat.hpp"
#include "ibvs/features/interaction.hpp"
#include "ibvs/geometry/so3.hpp"

namespace ibvs {

namespace {
/// The loss chain of /occlusion draws from (seed ^ this, trial): a generator of its own,
/// so the pixel noise of a trial is the same whatever the loss rate (common random numbers).
constexpr std::uint64_t kOcclusionSalt = 0x6f63636c7573696fULL;  // "occlusio"
}  // namespace

std::string_view to_string(Status s) {
  switch (s) {
    case Status::running: return "running";
    case Status::converged: return "converged";
    case Status::max_iterations: return "max_iterations";
    case Status::feature_lost: return "feature_lost";
    case Status::diverged: return "diverged";
    case Status::interrupted: return "interrupted";
  }
  return "unknown";
}

Workspace::Workspace(const Config& c)
    : n(c.points.cols()),
      features(*c.features),
      cartesian(c.features->cartesian_points()),
      m(c.features->rows(n)),
      X_c(3, n),
      s_true(2 * n), z(n), uv(2 * n), s(2 * n), e(m), s_star(2 * n), z_star(n),
      f(cartesian ? 0 : m), f_star(cartesian ? 0 : m),
      fwork(c.features->make_work(n)),
      zhat(n), zstd(n), depth_err(n), unc(n),
      L(m, 6), L_star(m, 6), L_mean(m, 6),
      pinv(m),
      estimator(c.make_estimator(EstimatorSetup{c.believed_camera, n, c.noise.pixel_sigma, c.control.dt,
                                                         c.noise.velocity_sigma_v, c.noise.velocity_sigma_w})) {
  extras.resize(static_cast<Eigen::Index>(estimator->extra_columns().size()), n);
  // Sized for the largest delay a trial of c can have (Monte Carlo may draw one).
  if (const int d = std::max(c.control.measurement_delay, c.monte_carlo.measurement_delay_max); d > 0) {
    in_flight.resize(static_cast<std::size_t>(d) + 1);
    for (PastFrame& slot : in_flight) slot = {VecX(2 * n), VecX(2 * n), VecX(n), VecX(m)};
  }
  if (c.occlusion.enabled()) {
    seen.assign(static_cast<std::size_t>(n), 1);
    lost.assign(static_cast<std::size_t>(n), 0);
    for (PastFrame& slot : in_flight) slot.seen.assign(static_cast<std::size_t>(n), 1);
  }
  if (const int d = std::max(c.control.command_delay, c.monte_carlo.command_delay_max); d > 0)
    commands.assign(static_cast<std::size_t>(d) + 1, Twist::Zero());
}

Trial::Trial(const Config& c, Workspace& ws, const TrialSetup& setup)
    : cfg_(c),
      ws_(ws),
      setup_(setup),
      rng_(c.seed, setup.trial),
      cMo_(setup.cMo),
      occlusion_rng_(c.seed ^ kOcclusionSalt, setup.trial),
      camera_(c.camera) {
  camera_.kud = setup.kud;
  occluding_ = c.occlusion.enabled();
  if (occluding_) {  // the workspace serves trial after trial: every point seen at the start
    std::fill(ws_.seen.begin(), ws_.seen.end(), 1);
    std::fill(ws_.lost.begin(), ws_.lost.end(), 0);
  }
  // The desired image: features and depths at cdMo, and L* built from them once.
  for (Eigen::Index i = 0; i < ws_.n; ++i) ws_.X_c.col(i) = setup.cdMo.act(setup.points.col(i));
  project(ws_.X_c, ws_.s_star, ws_.z_star);
  const Pinhole& cam = camera_;
  const Pinhole& bel = setup.believed;
  miscalibrated_ = bel.fx != cam.fx || bel.fy != cam.fy || bel.cx != cam.cx || bel.cy != cam.cy || cam.kud != 0 ||
                   bel.kdu != 0;
  undistorting_ = bel.kdu != 0;
  command_errors_ = setup.command_delay > 0 || setup.hand_eye_error;
  assert(static_cast<std::size_t>(setup.measurement_delay) < std::max<std::size_t>(ws.in_flight.size(), 1));
  assert(static_cast<std::size_t>(setup.command_delay) < std::max<std::size_t>(ws.commands.size(), 1));
  if (miscalibrated_)  // the goal image as the controller reads it: its pixels through the believed camera
    for (Eigen::Index i = 0; i < ws_.n; ++i)
      ws_.s_star.segment<2>(2 * i) = bel.read(cam.to_pixel_distorted(ws_.s_star.segment<2>(2 * i)));
  if (ws_.cartesian) {
    stack_interaction(ws_.s_star, ws_.z_star, ws_.L_star);
  } else {
    const SE3 identity;
    const FeatureView goal{ws_.s_star, ws_.s_star, ws_.z_star, identity};
    ws_.features.desired(goal, ws_.fwork.get(), ws_.f_star);
    ws_.features.interaction(goal, ws_.f_star, ws_.fwork.get(), ws_.L_star);
  }
  ws_.estimator->reset();
}

bool Trial::measure_features() {
  // The image-point errors of measure(), without e: the family forms its own after the estimate.
  auto& w = ws_;
  using A2 = Eigen::Array2d;
  const Pinhole& cam = setup_.believed;
  const A2 c(cam.cx, cam.cy), f(cam.fx, cam.fy);
  const double *s_star = w.s_star.data(), *uvm = w.uv.data(), *s_true = w.s_true.data();
  double* s = w.s.data();
  double px2 = 0, true2 = 0;
  for (Eigen::Index u = 0; u < 2 * w.n; u += 2) {
    const A2 ss = Eigen::Map<const A2>(s_star + u);
    const A2 si = (Eigen::Map<const A2>(uvm + u) - c) / f;
    Eigen::Map<A2>(s + u) = si;
    const A2 p = f * (si - ss), t = f * (Eigen::Map<const A2>(s_true + u) - ss);
    const A2 p2 = p * p, t2 = t * t;
    px2 += p2[0] + p2[1];
    true2 += t2[0] + t2[1];
  }
  e_norm_px_ = std::sqrt(px2);
  e_true_px_ = std::sqrt(true2);
  if (w.features.reads_pose()) measure_pose();
  return true;
}

void Trial::hide_points() {
  auto& w = ws_;
  const Occlusion& o = cfg_.occlusion;
  const Pinhole& bel = setup_.believed;
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  hidden_now_ = 0;
  for (Eigen::Index i = 0; i < w.n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    // Frame 0 shows every point (the estimators start from it); the chain
    // draws one uniform per point and frame from then on, whatever its state.
    if (k_ > 0 && setup_.loss_probability > 0) {
      const double u = occlusion_rng_.uniform();
      w.lost[ui] = w.lost[ui] ? u >= o.regain_probability : u < setup_.loss_probability;
    }
    const bool hidden = k_ > 0 && (w.lost[ui] || o.in_region(w.uv.segment<2>(2 * i)));
    w.seen[ui] = !hidden;
    if (hidden) {
      w.uv.segment<2>(2 * i).setConstant(nan);
      w.s.segment<2>(2 * i).setConstant(nan);
      w.e.segment<2>(2 * i).setZero();
      ++hidden_now_;
    }
  }
  hidden_point_frames_ += hidden_now_;
  if (hidden_now_ == 0) return;
  e_norm_ = w.e.norm();  // of the seen points
  double px2 = 0;
  for (Eigen::Index i = 0; i < w.n; ++i) {
    const double eu = bel.fx * w.e[2 * i], ev = bel.fy * w.e[2 * i + 1];
    px2 += eu * eu + ev * ev;
  }
  e_norm_px_ = std::sqrt(px2);
}

const MatX6* Trial::solve_seen(Vec6& Le) {
  auto& w = ws_;
  switch (cfg_.control.interaction) {
    case Interaction::current: stack_interaction(w.s, w.zhat, w.L); break;
    case Interaction::desired: w.L = w.L_star; break;
    case Interaction::mean:
      stack_interaction(w.s, w.zhat, w.L);
      w.L = 0.5 * (w.L + w.L_star);
      break;
  }
  L_pending_ = false;
  for (Eigen::Index i = 0; i < w.n; ++i)
    if (!w.seen[static_cast<std::size_t>(i)]) w.L.middleRows<2>(2 * i).setZero();
  if (w.n - hidden_now_ < 3) {  // rank < 6: no twist is determined by what is seen
    Le.setZero();
    ++blind_rows_;
  } else {
    w.pinv.solve(w.L, w.e, Le);
  }
  return &w.L;
}

bool Trial::read_undistorted() {
  // measure()'s end when the controller undistorts: s = believed.read(uv), and
  // for Cartesian points e = s - s* (the other families form theirs later).
  auto& w = ws_;
  const Pinhole& bel = setup_.believed;
  double px2 = 0, true2 = 0;
  for (Eigen::Index i = 0; i < w.n; ++i) {
    const Vec2 si = bel.read(w.uv.segment<2>(2 * i));
    const Vec2 ss = w.s_star.segment<2>(2 * i);
    w.s.segment<2>(2 * i) = si;
    if (w.cartesian) w.e.segment<2>(2 * i) = si - ss;
    const Vec2 p = (si - ss).cwiseProduct(Vec2(bel.fx, bel.fy));
    const Vec2 t = (w.s_true.segment<2>(2 * i) - ss).cwiseProduct(Vec2(bel.fx, bel.fy));
    px2 += p.squaredNorm(), true2 += t.squaredNorm();
  }
  if (w.cartesian) e_norm_ = w.e.norm();
  e_norm_px_ = std::sqrt(px2);
  e_true_px_ = std::sqrt(true2);
  if (!w.cartesian && w.features.reads_pose()) measure_pose();
  return true;
}

const MatX6* Trial::solve_features(Vec6& Le) {
  auto& w = ws_;
  const FeatureView now{w.s, w.s_true, w.zhat, w.cdMc};
  w.features.features(now, w.fwork.get(), w.f);
  w.features.error(w.f, w.f_star, w.e);
  e_norm_ = w.e.norm();
  const MatX6* L_hat = &w.L_star;
  if (cfg_.control.interaction != Interaction::desired) {
    w.features.interaction(now, w.f, w.fwork.get(), w.L);
    L_hat = &w.L;
  }
  if (cfg_.control.interaction == Interaction::mean) {
    w.L_mean = 0.5 * (w.L + w.L_star);
    L_hat = &w.L_mean;
  }
  w.pinv.solve(*L_hat, w.e, Le);
  return L_hat;
}

void Trial::measure_pose() {
  ws_.cdMc = setup_.cdMo * cMo_.inverse();
  const PoseNoise pn = ws_.features.pose_noise();
  if (pn.translation_sigma > 0 || pn.rotation_sigma > 0) {
    Vec6 n;
    for (int j = 0; j < 6; ++j) n[j] = ziggurat::normal(rng_);
    const SE3 noise(so3::exp(pn.rotation_sigma * n.tail<3>()), pn.translation_sigma * n.head<3>());
    ws_.cdMc = noise * ws_.cdMc;
  }
}

template <bool Lens>
[[gnu::always_inline]] inline bool Trial::project_points() {
  auto& w = ws_;
  // Local copies of the camera and the pose, and raw pointers: the stores into
  // the workspace cannot alias them, so nothing is reloaded per point.
  const Pinhole cam = camera_;
  const SE3 cMo = cMo_;
  const Eigen::Index n = w.n;
  const double* P = setup_.points.data();
  double *Xc = w.X_c.data(), *z = w.z.data(), *s_true = w.s_true.data(), *uvm = w.uv.data();
  // One projection per point serves the visibility test, s_true and the pixels
  // (the same divisions visible() and project() would each do again).
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vec3 X = cMo.act(Eigen::Map<const Vec3>(P + 3 * i));
    Eigen::Map<Vec3>(Xc + 3 * i) = X;
    if (!(X.z() > kMinDepth)) {
      fail(Status::feature_lost, fmt::format("point {} went behind the camera at iteration {}", i, k_));
      return false;
    }
    const Vec2 s_i(X.x() / X.z(), X.y() / X.z());
    const Vec2 uv = Lens ? cam.to_pixel_distorted(s_i) : cam.to_pixel(s_i);
    if (!cam.in_image(uv)) {
      fail(Status::feature_lost, fmt::format("point {} left the image at iteration {}", i, k_));
      return false;
    }
    z[i] = X.z();
    Eigen::Map<Vec2>(s_true + 2 * i) = s_i;
    Eigen::Map<Vec2>(uvm + 2 * i) = uv;
  }
  return true;
}

bool Trial::measure() {
  auto& w = ws_;
  // A separate loop for a distorting lens, so the pinhole's stays as it was.
  if (!(camera_.kud != 0 ? project_points<true>() : project_points<false>())) return false;
  const Pinhole cam = camera_;
  const Eigen::Index n = w.n;
  double *s_true = w.s_true.data(), *uvm = w.uv.data();

  // Fixed order of draws: per point, pixel noise (u, v), then the outlier test.
  // The noise normals are the ziggurat's: one 64-bit draw each, a quarter of
  // the polar method's time (docs/performance.md).
  // With a calibration error, the noise-free image as the controller would read it.
  const Pinhole bel = setup_.believed;
  if (miscalibrated_)
    for (Eigen::Index i = 0; i < n; ++i)
      Eigen::Map<Vec2>(s_true + 2 * i) = bel.read(Eigen::Map<const Vec2>(uvm + 2 * i));

  const NoiseParams& nz = cfg_.noise;
  const bool noisy = nz.pixel_sigma > 0 || nz.outlier_probability > 0;
  if (noisy) {
    const ziggurat::Tables& zig = ziggurat::tables();
    Rng rng = rng_;  // a local copy keeps the generator's state in registers across the draws
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Map<Vec2> uv(uvm + 2 * i);
      // One draw per statement: the order of evaluation of constructor
      // arguments is unspecified (GCC and Clang differ).
      if (nz.pixel_sigma > 0) {
        const double nu = ziggurat::normal(rng, zig);
        const double nv = ziggurat::normal(rng, zig);
        uv += nz.pixel_sigma * Vec2(nu, nv);
      }
      if (nz.outlier_probability > 0 && rng.uniform() < nz.outlier_probability) {
        const double ou = rng.uniform(0, cam.width - 1);
        const double ov = rng.uniform(0, cam.height - 1);
        uv = Vec2(ou, ov);
      }
    }
    rng_ = rng;
  }
  if (setup_.quantization_px > 0) {  // a detector of that resolution: the pixel grid, after the noise
    const double q = setup_.quantization_px;
    for (Eigen::Index u = 0; u < 2 * n; ++u) uvm[u] = q * std::round(uvm[u] / q);
  }

  if (undistorting_) return read_undistorted();  // out of line, as the other families
  if (!w.cartesian) return measure_features();  // out of line: the point path's code stays as it was

  // s = to_normalized(uv) with the believed camera, e = s - s*, and the pixel
  // norms, u and v in the two lanes of one Array2d (each lane the same
  // operations as written per coordinate).
  using A2 = Eigen::Array2d;
  const A2 c(bel.cx, bel.cy), f(bel.fx, bel.fy);
  const double* s_star = w.s_star.data();
  double *s = w.s.data(), *e = w.e.data();
  double px2 = 0, true2 = 0;
  for (Eigen::Index u = 0; u < 2 * n; u += 2) {
    const A2 ss = Eigen::Map<const A2>(s_star + u);
    const A2 si = (Eigen::Map<const A2>(uvm + u) - c) / f;  // Pinhole::to_normalized
    const A2 ei = si - ss;
    Eigen::Map<A2>(s + u) = si;
    Eigen::Map<A2>(e + u) = ei;
    const A2 p = f * ei, t = f * (Eigen::Map<const A2>(s_true + u) - ss);
    const A2 p2 = p * p, t2 = t * t;
    px2 += p2[0] + p2[1];
    true2 += t2[0] + t2[1];
  }
  e_norm_ = w.e.norm();
  e_norm_px_ = std::sqrt(px2);
  e_true_px_ = std::sqrt(true2);
  return true;
}

bool Trial::delay_measurement() {
  auto& w = ws_;
  const int d = setup_.measurement_delay;
  const std::size_t slots = w.in_flight.size();
  Workspace::PastFrame& now = w.in_flight[static_cast<std::size_t>(k_) % slots];
  now.s = w.s, now.s_true = w.s_true, now.z = w.z, now.e = w.e;
  now.e_norm = e_norm_, now.e_norm_px = e_norm_px_, now.e_true_px = e_true_px_;
  now.cdMc = w.cdMc, now.cMc_prev = cMc_prev_, now.v_prev = v_prev_;
  if (occluding_) now.seen = w.seen, now.hidden = hidden_now_;
  if (k_ < d) return false;
  const Workspace::PastFrame& seen = w.in_flight[static_cast<std::size_t>(k_ - d) % slots];
  w.s = seen.s, w.s_true = seen.s_true, w.z = seen.z, w.e = seen.e;
  e_norm_ = seen.e_norm, e_norm_px_ = seen.e_norm_px, e_true_px_ = seen.e_true_px;
  w.cdMc = seen.cdMc, cMc_prev_ = seen.cMc_prev, v_prev_ = seen.v_prev;
  if (occluding_) w.seen = seen.seen, hidden_now_ = seen.hidden;
  return true;
}

void Trial::command_delay(Twist& v_exec) {
  auto& w = ws_;
  if (w.commands.empty()) return;
  const std::size_t slots = w.commands.size();
  w.commands[static_cast<std::size_t>(k_) % slots] = v_;
  const int dc = setup_.command_delay;
  v_exec = k_ >= dc ? w.commands[static_cast<std::size_t>(k_ - dc) % slots] : Twist::Zero();
}

void Trial::hand_eye(Twist& v_exec) const {
  if (!setup_.hand_eye_error) return;
  // The twist moves c', cMc' = (R, t) from the camera: v_c = Ad(cMc') v_c'.
  const Mat3& R = setup_.hand_eye.rotation();
  const Vec3 w = R * v_exec.tail<3>();
  v_exec.head<3>() = R * v_exec.head<3>() + setup_.hand_eye.translation().cross(w);
  v_exec.tail<3>() = w;
}

Status Trial::wait_row(TraceSink* sink) {
  auto& w = ws_;
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  v_ = Twist::Zero();
  gain_ = 0, null_norm_ = 0, e_norm_ = nan;
  L_used_ = nullptr, L_pending_ = false;
  w.zhat.setConstant(nan), w.zstd.setConstant(nan);
  if (w.extras.size() > 0) w.extras.setConstant(nan);
  ++rows_;
  last_ = {e_norm_, e_norm_px_, e_true_px_, update_depth_errors()};
  if (sink) sink->row(*this);
  if (k_ >= cfg_.max_iterations) {
    status_ = Status::max_iterations;
  } else {
    cMc_prev_ = SE3(), v_prev_ = Twist::Zero();
    ++k_;
  }
  return status_;
}

Status Trial::step(TraceSink* sink) {
  if (status_ != Status::running) return status_;
  if (!measure()) return status_;
  if (occluding_) hide_points();
  auto& w = ws_;
  const int delay = setup_.measurement_delay;
  if (delay > 0 && !delay_measurement()) return wait_row(sink);

  const Frame frame{k_ - delay, w.s, w.z, w.z_star, cMc_prev_, v_prev_, occluding_ ? w.seen.data() : nullptr};
  w.estimator->estimate(frame, rng_, w.zhat, w.zstd);
  if (w.extras.rows() > 0) w.estimator->extra_values(w.extras);
  // Finite and positive: 0 < z <= DBL_MAX (NaN fails both).
  const auto usable = [](double zh) { return (zh > 0) & (zh <= std::numeric_limits<double>::max()); };
  bool all_usable = true;  // one pass without branches; the message's loop only on failure
  for (Eigen::Index i = 0; i < w.n; ++i) all_usable &= usable(w.zhat[i]);
  if (!all_usable) {
    for (Eigen::Index i = 0; i < w.n; ++i) {
      if (!usable(w.zhat[i])) {
        fail(Status::diverged, fmt::format("estimated depth of point {} is {} at iteration {}", i, w.zhat[i], k_));
        return status_;
      }
    }
  }

  // L_hat, and x = pinv(L_hat) e: from the points' closed forms where L_hat is
  // one point's matrix per point (current, desired), else from the matrix.
  const MatX6* L_hat = &w.L_star;
  Vec6 Le;
  if (!w.cartesian)
    L_hat = solve_features(Le);
  else if (occluding_)
    L_hat = solve_seen(Le);
  else switch (cfg_.control.interaction) {
    case Interaction::current:  // w.L itself is formed only if asked for (interaction_used())
      L_hat = &w.L;
      L_pending_ = true;
      w.pinv.solve_points(w.s, w.zhat, w.e, Le);
      break;
    case Interaction::mean:
      stack_interaction(w.s, w.zhat, w.L);
      L_pending_ = false;
      w.L_mean = 0.5 * (w.L + w.L_star);
      L_hat = &w.L_mean;
      w.pinv.solve(w.L_mean, w.e, Le);
      break;
    case Interaction::desired: w.pinv.solve_points(w.s_star, w.z_star, w.e, Le); break;
  }
  L_used_ = L_hat;
  if (k_ == delay) e0_ = e_norm_;
  if (cfg_.control.law == ControlLaw::large_projection) {
    gain_ = large_projection(interaction_used(), Le);
  } else {
    gain_ = control_law(cfg_.control, Le, v_);
    null_norm_ = 0;
  }
  if (occluding_ && w.n - hidden_now_ < 3) v_ = Twist::Zero(), null_norm_ = 0;  // blind: hold still
  bool finite = true;  // not allFinite(): its unrolled compare chain cost 80 instructions here
  for (int j = 0; j < 6; ++j) finite &= std::isfinite(v_[j]);
  if (!finite) {
    fail(Status::diverged, fmt::format("non-finite velocity at iteration {}", k_));
    return status_;
  }

  ++rows_;
  last_ = {e_norm_, e_norm_px_, e_true_px_, update_depth_errors()};
  if (sink) sink->row(*this);

  if (e_norm_ < cfg_.tolerance && hidden_now_ == 0) {  // a hidden point's error is unknown
    status_ = Status::converged;
  } else if (e_norm_ > cfg_.divergence_factor * std::max(e0_, cfg_.tolerance)) {
    fail(Status::diverged, fmt::format("||e|| = {:.4g} grew past {} times its start", e_norm_, cfg_.divergence_factor));
  } else if (k_ >= cfg_.max_iterations) {
    status_ = Status::max_iterations;
  } else {
    // Zero-order hold: the executed twist (with actuation noise) moves the camera
    // exactly, wMc <- wMc exp(v dt), i.e. cMo <- exp(v dt)^-1 cMo.
    Twist v_exec = v_;
    if (command_errors_) command_delay(v_exec);
    const NoiseParams& nz = cfg_.noise;
    const bool actuation_noise = nz.velocity_sigma_v > 0 || nz.velocity_sigma_w > 0;
    if (nz.velocity_sigma_v > 0)
      for (int j = 0; j < 3; ++j) v_exec[j] += nz.velocity_sigma_v * ziggurat::normal(rng_);
    if (nz.velocity_sigma_w > 0)
      for (int j = 3; j < 6; ++j) v_exec[j] += nz.velocity_sigma_w * ziggurat::normal(rng_);
    if (command_errors_) hand_eye(v_exec);
    const double dt = cfg_.control.dt;
    const SE3 cprevMc = SE3::exp(v_exec * dt);
    const SE3 cMcprev = cprevMc.inverse();
    cMo_ = cMcprev * cMo_;
    path_ += cprevMc.translation().norm();
    // The estimators know the commanded motion, not the executed one.
    cMc_prev_ = actuation_noise || command_errors_ ? SE3::exp(v_ * dt).inverse() : cMcprev;
    v_prev_ = v_;
    ++k_;
  }
  return status_;
}

double Trial::large_projection(const MatX6& L_hat, const Vec6& Le) {
  auto& w = ws_;
  const ControlParams& p = cfg_.control;
  const double lambda = p.adaptive ? (*p.adaptive)(Le.cwiseAbs().maxCoeff()) : p.gain;
  const NormTask task = norm_task(L_hat, w.e);
  const double sw = task.defined && e0_ > 0
                        ? switch_weight(e_norm_ / e0_, p.large_projection.switch_low, p.large_projection.switch_high)
                        : 0.0;
  if (p.large_projection.primary == LargeProjection::Primary::classic)
    v_ = -lambda * Le;
  else
    v_ = sw * norm_velocity(task, lambda) - (1 - sw) * lambda * Le;
  saturate(v_, p.max_translation_velocity, p.max_rotation_velocity);

  Twist z = Twist::Zero();
  // The active term needs every point's ray: off while one is hidden.
  if (p.active.enabled && sw > 0 && hidden_now_ == 0 && w.estimator->uncertainty(w.zhat, w.zstd, w.unc)) {
    const double fade = active_fade(w.unc.maxCoeff(), p.active.uncertainty_goal);
    z = sw * active_velocity(p.active, w.s, w.unc, fade, norm_projector(task), v_, active_dir_);
  }
  // Within the limits: the whole twist is scaled (the norm task slows with it,
  // z stays in its null space), as the classic law's saturation does.
  null_norm_ = 0;
  if (z.squaredNorm() > 0) {  // else v_ is left bit-identical to the law without z
    v_ += z;
    null_norm_ = saturate(v_, p.max_translation_velocity, p.max_rotation_velocity) * z.norm();
  }
  return lambda;
}

const MatX6& Trial::interaction_used() const {
  if (L_pending_) {
    stack_interaction(ws_.s, ws_.zhat, ws_.L);
    L_pending_ = false;
  }
  return L_used_ ? *L_used_ : ws_.L_star;
}

double Trial::interaction_condition() const {
  return L_used_ ? condition_number(interaction_used()) : std::numeric_limits<double>::quiet_NaN();
}

double Trial::excitation() const {
  if (hidden_now_ == 0) return ibvs::excitation(ws_.s, v_);
  // The seen points only: excitation()'s minimum over them, in place.
  double m = std::numeric_limits<double>::quiet_NaN();
  for (Eigen::Index i = 0; i < ws_.n; ++i)
    if (ws_.seen[static_cast<std::size_t>(i)]) m = std::fmin(m, point_excitation(ws_.s.segment<2>(2 * i), v_));
  return m;
}

std::pair<double, double> Trial::update_depth_errors() {
  // Two points per Array2d (each lane the scalar formula), summed in point order.
  using A2 = Eigen::Array2d;
  const Eigen::Index n = ws_.n;
  const double *zh = ws_.zhat.data(), *z = ws_.z.data();
  double* err = ws_.depth_err.data();
  double sum = 0, mx = 0;
  Eigen::Index i = 0;
  for (; i + 1 < n; i += 2) {
    const A2 zi = Eigen::Map<const A2>(z + i);
    const A2 ei = 100.0 * (Eigen::Map<const A2>(zh + i) - zi).abs() / zi;
    Eigen::Map<A2>(err + i) = ei;
    sum += ei[0], sum += ei[1];
    mx = std::max(std::max(mx, ei[0]), ei[1]);
  }
  if (i < n) {
    const double ei = err[i] = 100.0 * std::abs(zh[i] - z[i]) / z[i];
    sum += ei;
    mx = std::max(mx, ei);
  }
  return {n ? sum / static_cast<double>(n) : 0.0, mx};
}

TrialResult run_trial(const Config& c, Workspace& ws, const TrialSetup& setup, TraceSink* sink,
                      const std::atomic<bool>* stop) {
  Trial t(c, ws, setup);
  while (t.step(sink) == Status::running)
    if (stop && stop->load(std::memory_order_relaxed)) t.interrupt();
  return t.result();
}

TrialResult Trial::result() const {
  TrialResult r;
  r.status = status_;
  r.reason = reason_;
  r.rows = rows();
  r.iterations = rows() > 0 ? rows() - 1 : 0;
  r.path_length = path_length();
  r.final_error_norm = last_.error_norm;
  r.final_error_norm_px = last_.error_norm_px;
  r.final_true_error_norm_px = last_.true_error_norm_px;
  std::tie(r.depth_error_pct_mean, r.depth_error_pct_max) = last_.depth_error_pct;
  r.hidden_point_frames = hidden_point_frames_;
  r.blind_rows = blind_rows_;
  return r;
}

}  // namespace ibvs
