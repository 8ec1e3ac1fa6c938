#pragma once
// Conversions between the three rotation forms of the config:
// theta-u (axis*angle), roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll)) and
// unit quaternions [w, x, y, z].
#include "ibvs/types.hpp"

namespace ibvs::rotation {

Mat3 from_thetau(const Vec3& tu);
Vec3 to_thetau(const Mat3& R);

/// rpy = (roll, pitch, yaw), rad; R = Rz(yaw) * Ry(pitch) * Rx(roll).
Mat3 from_rpy(const Vec3& rpy);
/// Inverse of from_rpy with pitch in [-pi/2, pi/2]; at the gimbal lock roll is set to 0.
/// Backward stable: from_rpy(to_rpy(R)) reproduces R to a few ulp, even next to the lock.
Vec3 to_rpy(const Mat3& R);

/// q = (w, x, y, z); must be non-zero and finite, is normalized here (without
/// overflow: any finite magnitude up to the largest double gives its rotation).
Mat3 from_quaternion(const Vec4& wxyz);
/// Unit quaternion with w >= 0.
Vec4 to_quaternion(const Mat3& R);

}  // namespace ibvs::rotation
