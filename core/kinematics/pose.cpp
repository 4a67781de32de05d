#include "mmrel/core/kinematics/pose.hpp"

#include <cmath>

#include "mmrel/core/base/error.hpp"

namespace mmrel {

double wrapAngle(double rad) {
  double wrapped = std::remainder(rad, 2.0 * kPi);  // in [-pi, pi]
  if (wrapped <= -kPi) wrapped += 2.0 * kPi;
  return wrapped;
}

Eigen::Matrix3d rotationXYZ(double a, double b, double c) {
  return (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(b, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(c, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

Eigen::Vector3d anglesXYZ(const Eigen::Matrix3d& r) {
  // R = Rx(a)Ry(b)Rz(c): r02 = sin b, r12 = -sin a cos b, r22 = cos a cos b, r01 = -cos b sin c,
  // r00 = cos b cos c.
  const double cos_b = std::hypot(r(0, 0), r(0, 1));
  const double b = std::atan2(r(0, 2), cos_b);
  if (cos_b > 1e-12) {
    return {std::atan2(-r(1, 2), r(2, 2)), b, std::atan2(-r(0, 1), r(0, 0))};
  }
  // Gimbal lock: only a +- c is determined; take c = 0, then R = Rx(a) Ry(b) and r21 = sin a, r11 = cos a.
  return {std::atan2(r(2, 1), r(1, 1)), b, 0.0};
}

Transform transformFromPose(const Pose6& pose) {
  for (double v : pose) {
    if (!std::isfinite(v)) throw InputError("pose: every component must be finite, got " + formatValue(v));
  }
  Transform t = Transform::Identity();
  t.linear() = rotationXYZ(degToRad(pose[3]), degToRad(pose[4]), degToRad(pose[5]));
  t.translation() = Eigen::Vector3d(pose[0], pose[1], pose[2]);
  return t;
}

Pose6 poseFromTransform(const Transform& transform) {
  const Eigen::Vector3d p = transform.translation();
  const Eigen::Vector3d abc = anglesXYZ(transform.linear());
  return {p.x(), p.y(), p.z(), radToDeg(abc.x()), radToDeg(abc.y()), radToDeg(abc.z())};
}

PoseDifference poseDifference(const Transform& lhs, const Transform& rhs) {
  PoseDifference d;
  d.position_mm = (lhs.translation() - rhs.translation()).norm();
  const Eigen::Matrix3d delta = lhs.linear().transpose() * rhs.linear();
  d.rotation_rad = Eigen::AngleAxisd(delta).angle();
  return d;
}

Eigen::Matrix<double, 6, 1> poseError(const Transform& target, const Transform& current) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = target.translation() - current.translation();
  const Eigen::AngleAxisd turn(target.linear() * current.linear().transpose());
  e.tail<3>() = turn.angle() * turn.axis();
  return e;
}

}  // namespace mmrel
