#pragma once
// The immutable arm model (standard DH, Eq. 1) and its preallocated workspace (model / data split).
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/kinematics/pose.hpp"

namespace mmrel {

/// One link of a standard DH chain, Eq. 1: A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i), with
/// theta_i = q_i + offset_i. Lengths in mm, angles in radians.
struct DhLink {
  double a = 0.0;
  double d = 0.0;
  double alpha = 0.0;
  double offset = 0.0;
};

/// Deviations of the random inputs of one arm from their nominal values: link lengths a_i,
/// offsets d_i (mm) and joint clearances zeta_i (radians, Eq. 3: theta_i = q_i + offset_i + zeta_i).
struct ArmDeviation {
  Eigen::VectorXd delta_a;
  Eigen::VectorXd delta_d;
  Eigen::VectorXd clearance;
  /// Sets random input k in the stacked order of randomInputJacobian and RandomModel::stackedSigma:
  /// [a_1..a_n, d_1..d_n, zeta_1..zeta_n].
  void setStacked(int k, double value) {
    const int n = static_cast<int>(delta_a.size());
    (k < n ? delta_a[k] : k < 2 * n ? delta_d[k - n] : clearance[k - 2 * n]) = value;
  }
};

/// A serial arm: its DH links and the tool transform after the last link. Immutable once built.
class ArmModel {
 public:
  /// Throws InputError for an empty chain or a non-finite parameter.
  ArmModel(std::vector<DhLink> links, const Transform& tool);

  int dof() const { return static_cast<int>(links_.size()); }
  const std::vector<DhLink>& links() const { return links_; }
  const DhLink& link(int i) const { return links_[static_cast<std::size_t>(i)]; }
  const Transform& tool() const { return tool_; }
  /// The number of random inputs of the arm: a, d and a clearance per joint (3 n).
  int randomInputCount() const { return 3 * dof(); }
  /// cos and sin of the twist alpha_i, computed once.
  double cosAlpha(int i) const { return cos_alpha_[static_cast<std::size_t>(i)]; }
  double sinAlpha(int i) const { return sin_alpha_[static_cast<std::size_t>(i)]; }

 private:
  std::vector<DhLink> links_;
  Transform tool_;
  std::vector<double> cos_alpha_, sin_alpha_;
};

/// Workspace of one arm: frames of the last forward-kinematics call. Allocated once per model;
/// forwardKinematics never allocates.
struct ArmData {
  explicit ArmData(const ArmModel& model);
  /// frames[0] = identity (base), frames[i] = T_0^i after link i, frames[n] = flange.
  std::vector<Transform> frames;
  /// Flange * tool.
  Transform tool_pose = Transform::Identity();
};

/// Forward kinematics (Eq. 2): fills data.frames and data.tool_pose for joint angles q (radians),
/// optionally with deviations of the random inputs.
void forwardKinematics(const ArmModel& model, ArmData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const ArmDeviation* deviation = nullptr);

/// The tool point's position only (Eq. 2 applied to the tool origin), by the backward recursion
/// p <- Rz(theta_i) (Rx(alpha_i) p + a_i x) + d_i z from the tool point in the flange frame: no frames,
/// no allocation, about 3x cheaper than forwardKinematics. For the rare-event estimators' hot path.
Eigen::Vector3d toolPoint(const ArmModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                          const ArmDeviation* deviation = nullptr);
/// Convenience: the tool pose for joint angles q (allocates a workspace; not for hot loops).
Transform toolPose(const ArmModel& model, const Eigen::Ref<const Eigen::VectorXd>& q);

/// Position Jacobian of the tool point with respect to every random input of the arm, 3 x 3n, columns
/// ordered [a_1..a_n, d_1..d_n, zeta_1..zeta_n]. Uses the frames of the last forwardKinematics call.
/// d p / d a_i = x_i, d p / d d_i = z_{i-1}, d p / d zeta_i = z_{i-1} x (p - o_{i-1}).
Eigen::Matrix<double, 3, Eigen::Dynamic> randomInputJacobian(const ArmModel& model, const ArmData& data);

/// Geometric Jacobian of the tool frame with respect to the joint angles, 6 x n: rows 0-2 linear
/// velocity of the tool point, rows 3-5 angular velocity, both in the base frame.
Eigen::Matrix<double, 6, Eigen::Dynamic> geometricJacobian(const ArmModel& model, const ArmData& data);

}  // namespace mmrel
