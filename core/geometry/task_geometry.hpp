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

#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/kinematics/ik.hpp"
#include "mmrel/core/model/scenario.hpp"

namespace mmrel {

/// A component along the task: the component at every step (its ComponentId::step the step).
using TaskPath = std::vector<Component>;

struct TaskGeometry {
  std::vector<double> t;  ///< the steps, s
  /// Every arm's path in scenario order, then with a leader every follower's, in scenario order.
  std::vector<TaskPath> paths;
  std::size_t arms = 0;  ///< the arms' paths: [0, arms); the followers': [arms, paths.size())

  const TaskPath& path(std::size_t p) const { return paths.at(p); }
  std::size_t pathCount() const { return paths.size(); }
  std::size_t followers() const { return paths.size() - arms; }
  /// The path of a component (its arm and role, at any step), or pathCount() for none.
  std::size_t pathOf(const ComponentId& component) const {
    for (std::size_t p = 0; p < paths.size(); ++p)
      if (paths[p].front().id.samePath(component)) return p;
    return paths.size();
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
