#include "mmrel/core/geometry/task_geometry.hpp"

#include <cmath>
#include <cstdio>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/kinematics/leader_follower.hpp"
#include "mmrel/core/kinematics/pose.hpp"

namespace mmrel {

namespace {

// Four significant digits: a time or an angle for people, not a value to reproduce.
std::string shortValue(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", v);
  return text;
}

std::string timeOf(const std::vector<double>& t, std::size_t step) {
  return "t = " + shortValue(t[step]) + " s (step " + std::to_string(step) + ")";
}

// The follower's configurations along the leader's path, each the IK solution nearest the one before.
TaskPath followerPath(const Scenario& s, const SystemGeometry& g, const ArmSpec& arm,
                      const std::vector<double>& t, const IkOptions& options) {
  const ArmModel leader = s.robotOf(s.arms[static_cast<std::size_t>(s.armIndex(s.leader->arm))]).model();
  const ArmModel model = s.robotOf(arm).model();
  const Transform base = g.tree.transform(s.leader->arm, arm.name);  // T_B1^Bi, Eq. 23
  const Transform contact = transformFromPose(s.contacts.at(arm.name));
  const int index = s.armIndex(arm.name);
  TaskPath path;
  for (std::size_t k = 0; k < t.size(); ++k) {
    const Eigen::VectorXd& reference = k == 0 ? arm.q : path.back().q;
    Eigen::VectorXd q;
    try {
      q = solveFollower(arm.name, model, reference, base, toolPose(leader, s.leaderConfigurationAt(k)),
                        contact, options)
              .ik.best()
              .q;
    } catch (const UnreachablePoseError& e) {
      throw UnreachablePoseError("follower \"" + arm.name + "\" at " + timeOf(t, k) + ": " + e.what());
    }
    for (Eigen::Index j = 0; k > 0 && j < q.size(); ++j) {
      const double move = radToDeg(std::fabs(std::remainder(q[j] - reference[j], 2.0 * kPi)));
      if (move > kMaxFollowerStepDeg)
        throw InputError(
            "follower \"" + arm.name + "\" at " + timeOf(t, k) + ": joint " + std::to_string(j + 1) +
            " moves " + shortValue(move) + " deg from the step before (more than " +
            shortValue(kMaxFollowerStepDeg) +
            "): a switch of IK branch or a pass near a singular pose; refine the steps or change the path");
    }
    path.push_back({{index, ComponentRole::kFollower, k}, std::move(q)});
  }
  return path;
}

}  // namespace

TaskGeometry computeTaskGeometry(const Scenario& s, const SystemGeometry& g, const IkOptions& options) {
  if (!s.hasTask()) throw InputError("task: no arm has a trajectory");
  TaskGeometry task;
  task.t = s.taskTimes();
  for (std::size_t i = 0; i < s.arms.size(); ++i) {
    TaskPath path;
    for (std::size_t k = 0; k < task.t.size(); ++k)
      path.push_back(
          {{static_cast<int>(i), ComponentRole::kArm, k}, s.configurationAt(static_cast<int>(i), k)});
    task.paths.push_back(std::move(path));
  }
  task.arms = task.paths.size();
  if (!s.leader) return task;
  for (const ArmSpec& arm : s.arms)
    if (arm.name != s.leader->arm) task.paths.push_back(followerPath(s, g, arm, task.t, options));
  return task;
}

}  // namespace mmrel
