#pragma once
// The configurations of a task: every arm along its own trajectory (or holding its q), and with a
// leader each follower at the configurations that track the leader's path: at every step Eq. 30 gives
// the follower's target from the leader's actual pose, and Eq. 31 the IK solution nearest the
// follower's configuration at the previous step (its desired one at the first), so the path stays on
// one branch.
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/io/scenario.hpp"
#include "mmrel/core/kinematics/ik.hpp"
#include "mmrel/core/kinematics/system_geometry.hpp"

namespace mmrel {

/// One component's configurations along the task.
struct TaskPath {
  std::string name;  ///< the arm's name, or with a prime a follower's ("R2'")
  int arm = 0;       ///< index into Scenario::arms
  bool follower = false;
  std::vector<Eigen::VectorXd> q;  ///< radians, one per step
};

struct TaskGeometry {
  std::vector<double> t;            ///< the steps, s
  std::vector<TaskPath> arms;       ///< every arm, in scenario order
  std::vector<TaskPath> followers;  ///< with a leader: every follower, in scenario order

  /// Path c of the task's order: the arms first, then the followers.
  const TaskPath& path(std::size_t c) const { return c < arms.size() ? arms[c] : followers[c - arms.size()]; }
  std::size_t pathCount() const { return arms.size() + followers.size(); }
  /// The path of a scenario component: its arm's, or with `follower` that arm's tracking path.
  std::size_t pathOf(const ComponentRef& component) const {
    for (std::size_t f = 0; component.follower && f < followers.size(); ++f)
      if (followers[f].arm == component.arm) return arms.size() + f;
    return static_cast<std::size_t>(component.arm);
  }
};

/// A follower joint moving more than this between two steps is taken for a switch of IK branch (or a
/// pass near a singular pose), which the task refuses rather than sampling a jump the arm cannot make.
inline constexpr double kMaxFollowerStepDeg = 45.0;

/// Throws InputError if the scenario has no task or a follower's IK jumps (naming the follower, the
/// time and the joint), UnreachablePoseError if a step cannot be reached (naming the time).
TaskGeometry computeTaskGeometry(const Scenario& scenario, const SystemGeometry& geometry,
                                 const IkOptions& ik_options = {});

}  // namespace mmrel
