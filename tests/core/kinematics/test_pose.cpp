#include <gtest/gtest.h>

#include <cmath>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/kinematics/pose.hpp"

namespace mmrel {
namespace {

TEST(Pose, RoundTripThroughTransform) {
  const Pose6 p{12.5, -3.25, 400.0, 172.85, -78.55, 11.75};
  const Pose6 back = poseFromTransform(transformFromPose(p));
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(back[i], p[i], 1e-10) << i;
}

TEST(Pose, ConventionIsIntrinsicXYZ) {
  // R = Rx(a) Ry(b) Rz(c): rotating e_z by Rz does nothing, then Ry(90) maps it to e_x, Rx leaves e_x.
  const Transform t = transformFromPose({0, 0, 0, 30, 90, 45});
  const Eigen::Vector3d z = t.linear() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR((z - Eigen::Vector3d::UnitX()).norm(), 0.0, 1e-15);
  // And a pure Rx(a) maps e_y to (0, cos a, sin a).
  const Eigen::Vector3d y = transformFromPose({0, 0, 0, 30, 0, 0}).linear() * Eigen::Vector3d::UnitY();
  EXPECT_NEAR(y.z(), 0.5, 1e-15);
}

TEST(Pose, GimbalLockStillReproducesTheRotation) {
  const Transform t = transformFromPose({1, 2, 3, 40, 90, -25});
  const Transform back = transformFromPose(poseFromTransform(t));
  EXPECT_LT(poseDifference(t, back).rotation_rad, 1e-12);
  EXPECT_LT(poseDifference(t, back).position_mm, 1e-12);
}

TEST(Pose, InverseComposesToIdentity) {
  const Transform t = transformFromPose({610.33, 100.0, 2.92, 0, 0, -128});
  const Transform id = t * t.inverse();
  EXPECT_LT(poseDifference(id, Transform::Identity()).position_mm, 1e-12);
  EXPECT_LT(poseDifference(id, Transform::Identity()).rotation_rad, 1e-15);
}

TEST(Pose, NonFiniteIsAnError) {
  EXPECT_THROW(transformFromPose({0, 0, NAN, 0, 0, 0}), InputError);
}

TEST(Pose, WrapAngle) {
  EXPECT_DOUBLE_EQ(wrapAngle(3 * kPi), kPi);
  EXPECT_DOUBLE_EQ(wrapAngle(-kPi), kPi);
  EXPECT_NEAR(wrapAngle(2 * kPi + 0.1), 0.1, 1e-15);
}

}  // namespace
}  // namespace mmrel
