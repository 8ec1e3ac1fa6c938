#pragma once
// Fixed-size Eigen aliases used everywhere, so signatures read like the math.
#include <Eigen/Core>

namespace ibvs {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Vec5 = Eigen::Matrix<double, 5, 1>;  // an ellipse (xc, yc, n20, n11, n02)
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Twist = Vec6;  // (vx, vy, vz, wx, wy, wz), camera frame
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat26 = Eigen::Matrix<double, 2, 6>;
using Mat56 = Eigen::Matrix<double, 5, 6>;
using Mat23 = Eigen::Matrix<double, 2, 3>;

using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;
using MatX6 = Eigen::Matrix<double, Eigen::Dynamic, 6>;  // stacked interaction matrix (2N x 6)
using Mat6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Points3 = Eigen::Matrix3Xd;                        // one 3D point per column
using Points2 = Eigen::Matrix2Xd;                        // one image point per column

}  // namespace ibvs
