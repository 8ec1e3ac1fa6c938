#pragma once
// Point features in other coordinates than the spec's Cartesian (x, y): polar
// (ViSP's vpFeaturePointPolar) and on the unit sphere (Corke's spherical camera).
#include "ibvs/types.hpp"

namespace ibvs {

/// (rho, theta) of the normalized point (x, y): rho = |(x, y)|, theta = atan2(y, x)
/// (vpFeatureBuilder::create(vpFeaturePointPolar&, const vpPoint&)).
inline Vec2 polar_point(double x, double y) { return {std::sqrt(x * x + y * y), std::atan2(y, x)}; }

/// Interaction matrix of (rho, theta) at depth Z (ViSP 3.5 vpFeaturePointPolar::interaction;
/// Chaumette & Hutchinson 2006, sec. IV-A; Iwatsuki & Okiyama 2005).
Mat26 polar_interaction(double rho, double theta, double Z);

/// (phi, theta) on the unit sphere of the ray (x, y, 1): longitude phi = atan2(y, x),
/// colatitude theta = atan2(|(x, y)|, 1) from the optical axis (Corke 2010, "Spherical
/// image-based visual servo and structure estimation"; Corke's SphericalCamera order).
inline Vec2 sphere_point(double x, double y) { return {std::atan2(y, x), std::atan2(std::sqrt(x * x + y * y), 1.0)}; }

/// Interaction matrix of (phi, theta) for a point at range R = |X| from the camera centre
/// (Corke 2010, eq. 6): by the chain rule through d(phi, theta)/dX and dX/dt = -v - w x X.
Mat26 sphere_interaction(double phi, double theta, double R);

}  // namespace ibvs
