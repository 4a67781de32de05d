#include <gtest/gtest.h>

#include <cmath>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/kinematics/arm.hpp"
#include "paper_fixture.hpp"

namespace mmrel {
namespace {

using test::degrees;
using test::paperArm;

// Eq. 1 written out as a plain 4x4 matrix, independent of the library's implementation.
Eigen::Matrix4d eq1(double theta, double d, double a, double alpha) {
  Eigen::Matrix4d m;
  m << std::cos(theta), -std::sin(theta) * std::cos(alpha), std::sin(theta) * std::sin(alpha),
      a * std::cos(theta), std::sin(theta), std::cos(theta) * std::cos(alpha),
      -std::cos(theta) * std::sin(alpha), a * std::sin(theta), 0, std::sin(alpha), std::cos(alpha), d, 0, 0,
      0, 1;
  return m;
}

TEST(Kinematics, ForwardKinematicsIsTheProductOfEq1) {
  const ArmModel model = paperArm();
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(rng, 6);
    Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
    for (int i = 0; i < 6; ++i) {
      const DhLink& l = model.link(i);
      t = t * eq1(q[i] + l.offset, l.d, l.a, l.alpha);
    }
    t = t * model.tool().matrix();
    EXPECT_LT((toolPose(model, q).matrix() - t).cwiseAbs().maxCoeff(), 1e-10);
  }
}

TEST(Kinematics, ToolPointRecursionEqualsForwardKinematics) {
  const ArmModel model = paperArm();
  ArmData data(model);
  std::mt19937_64 rng(8);
  std::normal_distribution<double> normal;
  ArmDeviation deviation{Eigen::VectorXd(6), Eigen::VectorXd(6), Eigen::VectorXd(6)};
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(rng, 6);
    for (int i = 0; i < 6; ++i) {
      deviation.delta_a[i] = normal(rng);
      deviation.delta_d[i] = normal(rng);
      deviation.clearance[i] = 0.01 * normal(rng);
    }
    forwardKinematics(model, data, q, &deviation);
    EXPECT_LT((toolPoint(model, q, &deviation) - data.tool_pose.translation()).norm(), 1e-10);
    EXPECT_LT((toolPoint(model, q) - toolPose(model, q).translation()).norm(), 1e-10);
  }
}

TEST(Kinematics, LeaderPoseOfSection43) {
  // docs/reproduction.md: FK of theta_R1 gives [371.36, 30.88, 511.38, 172.85, -78.55, 11.75] (the paper's
  // printed x = 168.95 is a typo, so x is checked against the recomputed value).
  const Pose6 p = poseFromTransform(toolPose(paperArm(), degrees({4.12, 21.80, 8.01, 3.98, 48.75, 22.57})));
  const Pose6 expected{371.36, 30.88, 511.38, 172.85, -78.55, 11.75};
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(p[i], expected[i], 0.03) << i;
  for (int i = 3; i < 6; ++i) EXPECT_NEAR(p[i], expected[i], 0.01) << i;
}

TEST(Kinematics, RandomInputJacobianMatchesCentralDifferences) {
  const ArmModel model = paperArm();
  const int n = model.dof();
  ArmData data(model), probe(model);
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(rng, n);
    forwardKinematics(model, data, q);
    const auto jac = randomInputJacobian(model, data);
    for (int k = 0; k < 3 * n; ++k) {
      const double h = k < 2 * n ? 1e-3 : 1e-5;  // mm for a and d, radians for clearances
      ArmDeviation plus{Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)};
      ArmDeviation minus = plus;
      Eigen::VectorXd* target_plus = k < n ? &plus.delta_a : (k < 2 * n ? &plus.delta_d : &plus.clearance);
      Eigen::VectorXd* target_minus =
          k < n ? &minus.delta_a : (k < 2 * n ? &minus.delta_d : &minus.clearance);
      (*target_plus)[k % n] = h;
      (*target_minus)[k % n] = -h;
      forwardKinematics(model, probe, q, &plus);
      const Eigen::Vector3d p_plus = probe.tool_pose.translation();
      forwardKinematics(model, probe, q, &minus);
      const Eigen::Vector3d p_minus = probe.tool_pose.translation();
      const Eigen::Vector3d numeric = (p_plus - p_minus) / (2.0 * h);
      const double scale = std::max(numeric.norm(), 1.0);
      EXPECT_LT((jac.col(k) - numeric).norm() / scale, 1e-7) << "input " << k << " trial " << trial;
    }
  }
}

TEST(Kinematics, GeometricJacobianMatchesCentralDifferences) {
  const ArmModel model = paperArm();
  ArmData data(model);
  std::mt19937_64 rng(13);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(rng, 6);
    forwardKinematics(model, data, q);
    const auto jac = geometricJacobian(model, data);
    const Transform t0 = data.tool_pose;
    for (int i = 0; i < 6; ++i) {
      const double h = 1e-6;
      Eigen::VectorXd qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Transform tp = toolPose(model, qp), tm = toolPose(model, qm);
      const Eigen::Vector3d v = (tp.translation() - tm.translation()) / (2 * h);
      const Eigen::AngleAxisd w(tp.linear() * tm.linear().transpose());
      const Eigen::Vector3d omega = w.angle() * w.axis() / (2 * h);
      EXPECT_LT((jac.col(i).head<3>() - v).norm() / std::max(1.0, v.norm()), 1e-7);
      EXPECT_LT((jac.col(i).tail<3>() - omega).norm(), 1e-7);
    }
    (void)t0;
  }
}

TEST(Kinematics, BadInputIsAnError) {
  EXPECT_THROW(ArmModel({}, Transform::Identity()), InputError);
  EXPECT_THROW(ArmModel({DhLink{NAN, 0, 0, 0}}, Transform::Identity()), InputError);
  const ArmModel model = paperArm();
  ArmData data(model);
  EXPECT_THROW(forwardKinematics(model, data, Eigen::VectorXd::Zero(5)), InputError);
}

}  // namespace
}  // namespace mmrel
