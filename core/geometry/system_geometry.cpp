#include "mmrel/core/geometry/system_geometry.hpp"

#include "mmrel/core/base/error.hpp"

namespace mmrel {

std::vector<CalibrationOutcome> computeCalibrations(const Scenario& scenario) {
  std::vector<CalibrationOutcome> out;
  for (std::size_t i = 0; i < scenario.calibration.size(); ++i) {
    const CalibrationSpec& spec = scenario.calibration[i];
    CalibrationOutcome c;
    c.first = spec.first;
    c.second = spec.second;
    try {
      if (spec.pose) {
        c.method = CalibrationMethod::kGiven;
        c.transform = transformFromPose(*spec.pose);
      } else {
        c.method = spec.method;
        if (spec.method == CalibrationMethod::kTwoPoint) {
          c.two_point = calibrateTwoPoint(spec.points_in_first, spec.points_in_second);
          c.transform = c.two_point->transform;
        } else {
          c.transform = calibrate(spec.method, spec.points_in_first, spec.points_in_second);
        }
        c.residual_rms_mm = calibrationResidual(c.transform, spec.points_in_first, spec.points_in_second);
      }
    } catch (const InputError& e) {
      throw InputError("/calibration/" + std::to_string(i) + ": " + e.what());
    }
    out.push_back(std::move(c));
  }
  return out;
}

SystemGeometry computeSystemGeometry(const Scenario& scenario, const IkOptions& ik_options) {
  SystemGeometry g;
  for (const ArmSpec& arm : scenario.arms) {
    g.arms.push_back({arm.name, toolPose(scenario.robotOf(arm).model(), arm.q)});
  }
  g.calibrations = computeCalibrations(scenario);
  for (std::size_t i = 0; i < g.calibrations.size(); ++i) {
    try {
      g.tree.add(g.calibrations[i].first, g.calibrations[i].second, g.calibrations[i].transform);
    } catch (const InputError& e) {
      throw InputError("/calibration/" + std::to_string(i) + "/frames: " + e.what());
    }
  }
  if (!scenario.leader) return g;

  const LeaderSpec& leader_spec = *scenario.leader;
  const ArmSpec& leader_arm = scenario.arms[static_cast<std::size_t>(scenario.armIndex(leader_spec.arm))];
  LeaderGeometry leader;
  leader.arm = leader_spec.arm;
  leader.q_actual = leader_spec.q_actual;
  leader.tool_pose = toolPose(scenario.robotOf(leader_arm).model(), leader_spec.q_actual);
  g.leader = leader;

  for (const ArmSpec& arm : scenario.arms) {
    if (arm.name == leader.arm) continue;
    if (!g.tree.connected(leader.arm, arm.name)) {
      throw InputError("/calibration: no chain of calibrations connects the leader \"" + leader.arm +
                       "\" to the follower \"" + arm.name + "\"");
    }
    const Transform base = g.tree.transform(leader.arm, arm.name);  // T_B1^Bi, Eq. 23
    const Transform contact = transformFromPose(scenario.contacts.at(arm.name));
    g.followers.push_back(solveFollower(arm.name, scenario.robotOf(arm).model(), arm.q, base,
                                        leader.tool_pose, contact, ik_options));
  }
  return g;
}

}  // namespace mmrel
