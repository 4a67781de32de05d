#pragma once
// Leader-follower conversion (Section 4.3): the followers' target poses from the leader's actual
// pose (Eq. 30) and their joint angles by inverse kinematics (Eq. 31).
#include <string>
#include <vector>

#include "mmrel/core/kinematics/arm.hpp"
#include "mmrel/core/kinematics/ik.hpp"
#include "mmrel/core/kinematics/pose.hpp"

namespace mmrel {

/// Eq. 30: T_Bi^Pi = (T_B1^Bi)^-1 * T_B1^P1 * (T_Pi^P1)^-1, where contact is the pose printed as
/// T_p1^pi in the paper and (T_Pi^P1)^-1 is taken as its inverse (the reading that reproduces the
/// paper's targets, see docs/reproduction.md).
Transform followerTargetPose(const Transform& leader_base_T_follower_base, const Transform& leader_tool_pose,
                             const Transform& contact);

struct FollowerSolution {
  std::string name;
  Transform target_pose = Transform::Identity();  ///< T_Bi^Pi, the follower's tool pose
  IkResult ik;                                    ///< every solution, and the one nearest q_desired
};

/// Eq. 31: the follower's joint angles reaching the target, nearest its own desired configuration.
FollowerSolution solveFollower(const std::string& name, const ArmModel& follower,
                               const Eigen::VectorXd& q_desired, const Transform& leader_base_T_follower_base,
                               const Transform& leader_tool_pose, const Transform& contact,
                               const IkOptions& options = {});

}  // namespace mmrel
