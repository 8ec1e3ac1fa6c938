#pragma once
// Pinhole camera, pixels <-> normalized coordinates, with ViSP's radial
// distortion model (vpCameraParameters' kud and kdu, one coefficient each way).
#include "ibvs/types.hpp"

namespace ibvs {

struct Pinhole {
  double fx = 1000, fy = 1000, cx = 320, cy = 240;
  int width = 640, height = 480;
  double kud = 0;  // undistorted -> distorted: what the lens does
  double kdu = 0;  // distorted -> undistorted: the model pixels are read with

  Vec2 to_pixel(const Vec2& xy) const { return {cx + fx * xy.x(), cy + fy * xy.y()}; }
  Vec2 to_normalized(const Vec2& uv) const { return {(uv.x() - cx) / fx, (uv.y() - cy) / fy}; }
  /// The pixel of normalized point xy through the lens: u = cx + fx x (1 + kud r^2),
  /// r^2 = x^2 + y^2 (ViSP's vpMeterPixelConversion::convertPointWithDistortion).
  Vec2 to_pixel_distorted(const Vec2& xy) const { return to_pixel(xy * (1 + kud * xy.squaredNorm())); }
  /// A measured pixel read back: x = (u - cx) / fx (1 + kdu r_d^2), r_d the
  /// pinhole reading's radius (vpPixelMeterConversion::convertPointWithDistortion);
  /// the pinhole reading when kdu = 0.
  Vec2 read(const Vec2& uv) const {
    const Vec2 xd = to_normalized(uv);
    return kdu == 0 ? xd : Vec2(xd * (1 + kdu * xd.squaredNorm()));
  }
  /// Inside the sensor: 0 <= u <= width - 1 and 0 <= v <= height - 1 (pixel centres).
  bool in_image(const Vec2& uv) const {
    return uv.x() >= 0 && uv.x() <= width - 1 && uv.y() >= 0 && uv.y() <= height - 1;
  }
};

/// Smallest depth a point may have to count as in front of the camera (m).
inline constexpr double kMinDepth = 1e-6;

/// A camera-frame point is visible when it is in front of the camera and its
/// projection falls inside the image.
inline bool visible(const Pinhole& cam, const Vec3& X_c) {
  if (!(X_c.z() > kMinDepth)) return false;
  return cam.in_image(cam.to_pixel(X_c.head<2>() / X_c.z()));
}

}  // namespace ibvs
