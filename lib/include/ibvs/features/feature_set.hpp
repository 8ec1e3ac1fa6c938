#pragma once
// A feature set is what the servo sees: its rows of s and s*, its interaction
// matrix L(s, unknowns), and what it reads to form them. Every family is
// measured from the scene's image points (the points themselves, the points a
// line or a contour is fitted from, the points moments are computed over), so
// pixel noise, visibility and the depth estimators act on points for every
// family; a family's unknowns are those points' depths (a plane fitted to them
// where its L needs a plane). The model is immutable and shared by threads;
// per-thread state lives in a FeatureWork it makes (Pinocchio's Model/Data).
#include <memory>
#include <string>
#include <string_view>

#include "ibvs/features/angle.hpp"
#include "ibvs/geometry/se3.hpp"
#include "ibvs/types.hpp"

namespace ibvs {

/// What a family reads at one pose.
struct FeatureView {
  const VecX& s;       // normalized image points (x0, y0, x1, ...), measured
  const VecX& s_true;  // the same without noise: only to keep a fitted line's orientation continuous
  const VecX& z;       // depths assumed for the points (estimated; desired at the goal)
  const SE3& cdMc;     // measured camera pose in the desired camera frame (pose-based families)
};

/// Noise of a measured pose (PBVS, 2 1/2 D): cdMc is measured as
/// exp(n) cdMc with n's translation and rotation components drawn N(0, sigma^2).
struct PoseNoise {
  double translation_sigma = 0;  // m
  double rotation_sigma = 0;     // rad
};

/// A family's per-thread buffers and trial state (the desired references of moments, say).
class FeatureWork {
 public:
  virtual ~FeatureWork() = default;
};

class FeatureSet {
 public:
  virtual ~FeatureSet() = default;

  virtual std::string_view family() const = 0;
  /// Rows of s for n scene points.
  virtual Eigen::Index rows(Eigen::Index n_points) const = 0;
  /// Trace column of row j ("rho_0", "theta_0", ...).
  virtual std::string column(Eigen::Index j) const = 0;
  /// Whether the family is the spec's Cartesian points: the loop then takes its
  /// closed-form path (s is the points themselves, L from stack_interaction).
  virtual bool cartesian_points() const { return false; }
  /// Whether s and L read the measured pose (view.cdMc): PBVS and 2 1/2 D.
  virtual bool reads_pose() const { return false; }
  /// Whether s or L read the points' depths (false for PBVS: no unknowns).
  virtual bool reads_depths() const { return true; }
  virtual PoseNoise pose_noise() const { return {}; }

  virtual std::unique_ptr<FeatureWork> make_work(Eigen::Index n_points) const {
    (void)n_points;
    return nullptr;
  }
  /// Once per trial, at the goal: s* (and whatever reference the family keeps in w).
  virtual void desired(const FeatureView& v, FeatureWork* w, Eigen::Ref<VecX> s_star) const { features(v, w, s_star); }
  virtual void features(const FeatureView& v, FeatureWork* w, Eigen::Ref<VecX> s) const = 0;
  /// L at view v whose features are s.
  virtual void interaction(const FeatureView& v, const VecX& s, FeatureWork* w, Eigen::Ref<MatX6> L) const = 0;
  /// e = s - s*, angles wrapped into [-pi, pi) where the family has them.
  virtual void error(const VecX& s, const VecX& s_star, Eigen::Ref<VecX> e) const { e = s - s_star; }
};


}  // namespace ibvs
