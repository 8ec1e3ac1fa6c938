#pragma once
// Pose features of position-based and 2 1/2 D servoing (ViSP 3.5's
// vpFeatureTranslation and vpFeatureThetaU, of cdMc: the current camera frame
// in the desired one).
#include "ibvs/types.hpp"

namespace ibvs {

/// L_w of theta-u of cdRc: d(theta u)/dt = L_w w (ViSP 3.5 vpFeatureThetaU::interaction,
/// cdRc; Malis, Chaumette & Boudet 1999): [theta u / 2]x + I + (1 - sinc(theta) / sinc^2(theta / 2)) [u]x^2,
/// the last term only for theta >= 1e-6 as in ViSP.
Mat3 thetau_interaction(const Vec3& tu);

}  // namespace ibvs
