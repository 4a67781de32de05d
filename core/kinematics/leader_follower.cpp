#include "mmrel/core/kinematics/leader_follower.hpp"

#include "mmrel/core/base/error.hpp"

namespace mmrel {

Transform followerTargetPose(const Transform& leader_base_T_follower_base, const Transform& leader_tool_pose,
                             const Transform& contact) {
  return leader_base_T_follower_base.inverse() * leader_tool_pose * contact.inverse();  // Eq. 30
}

FollowerSolution solveFollower(const std::string& name, const ArmModel& follower,
                               const Eigen::VectorXd& q_desired, const Transform& leader_base_T_follower_base,
                               const Transform& leader_tool_pose, const Transform& contact,
                               const IkOptions& options) {
  FollowerSolution s;
  s.name = name;
  s.target_pose = followerTargetPose(leader_base_T_follower_base, leader_tool_pose, contact);
  try {
    s.ik = inverseKinematics(follower, s.target_pose, q_desired, options);  // Eq. 31
  } catch (const UnreachablePoseError& e) {
    throw UnreachablePoseError("follower \"" + name + "\": " + e.what());
  }
  return s;
}

}  // namespace mmrel
