#pragma once
// Rigid transforms and the paper's six-number pose [x, y, z, a, b, c].
//
// A pose is a position in mm plus intrinsic X-Y-Z angles in degrees: R = Rx(a) * Ry(b) * Rz(c)
// (the paper's "RPY" of Section 4, which reproduces its printed numbers; see docs/reproduction.md).
// Inside mmrel every angle is in radians; only Pose6 carries degrees.
#include <array>
#include <cmath>

#include <Eigen/Geometry>

namespace mmrel {

using Transform = Eigen::Isometry3d;
/// [x, y, z] in mm, [a, b, c] in degrees, R = Rx(a) Ry(b) Rz(c).
using Pose6 = std::array<double, 6>;

constexpr double kPi = 3.14159265358979323846;
constexpr double degToRad(double deg) {
  return deg * (kPi / 180.0);
}
constexpr double radToDeg(double rad) {
  return rad * (180.0 / kPi);
}
/// An angle given in degrees (a joint angle, a DH twist or offset), reduced exactly to [-180, 180]
/// (std::remainder is exact), in radians. Any multiple of 360 added gives the same pose, and a clearance
/// of 1e-3 rad is not lost next to the angle (at q = 360e15 deg the spacing of doubles is 64). Angles
/// within [-180, 180] are converted as degToRad does.
inline double angleToRad(double deg) {
  return degToRad(std::remainder(deg, 360.0));
}

/// Wraps an angle in radians to (-pi, pi].
double wrapAngle(double rad);

/// R = Rx(a) Ry(b) Rz(c), angles in radians.
Eigen::Matrix3d rotationXYZ(double a, double b, double c);

/// Angles (a, b, c) in radians with R = Rx(a) Ry(b) Rz(c), b in [-pi/2, pi/2]. At gimbal lock
/// (|b| = pi/2) c is set to 0.
Eigen::Vector3d anglesXYZ(const Eigen::Matrix3d& rotation);

Transform transformFromPose(const Pose6& pose);
Pose6 poseFromTransform(const Transform& transform);

/// Position distance in mm and rotation angle in radians between two transforms.
struct PoseDifference {
  double position_mm = 0.0;
  double rotation_rad = 0.0;
};
PoseDifference poseDifference(const Transform& lhs, const Transform& rhs);
/// The error of `current` against `target` as a 6-vector, both in the base frame: the position (mm) and
/// the rotation vector (rad) that turns current into target.
Eigen::Matrix<double, 6, 1> poseError(const Transform& target, const Transform& current);

}  // namespace mmrel
