#pragma once
// The kinematic part of the pipeline on a scenario: nominal tool poses of every arm, the calibrated
// base transforms, the leader's actual pose and the followers' targets and joint angles.
#include <optional>
#include <string>
#include <vector>

#include "mmrel/core/kinematics/calibration.hpp"
#include "mmrel/core/kinematics/ik.hpp"
#include "mmrel/core/kinematics/leader_follower.hpp"
#include "mmrel/core/model/scenario.hpp"

namespace mmrel {

struct ArmGeometry {
  std::string name;
  Transform tool_pose = Transform::Identity();  ///< nominal tool pose at the desired q, own base frame
};

struct CalibrationOutcome {
  std::string first, second;
  CalibrationMethod method = CalibrationMethod::kGiven;
  Transform transform = Transform::Identity();   ///< T_first^second
  std::optional<TwoPointCalibration> two_point;  ///< the Table 6 quantities, for "two-point"
  double residual_rms_mm = 0.0;                  ///< fit of the points (0 for a given pose)
};

struct LeaderGeometry {
  std::string arm;
  Eigen::VectorXd q_actual;
  Transform tool_pose = Transform::Identity();  ///< T_B1^P1
};

struct SystemGeometry {
  std::vector<ArmGeometry> arms;
  std::vector<CalibrationOutcome> calibrations;
  CalibrationTree tree;
  std::optional<LeaderGeometry> leader;
  std::vector<FollowerSolution> followers;  ///< in scenario arm order, leader excluded
};

/// Runs calibration and the leader-follower conversion. Throws InputError (bad or degenerate data,
/// a follower not connected to the leader by calibrations) or UnreachablePoseError.
SystemGeometry computeSystemGeometry(const Scenario& scenario, const IkOptions& ik_options = {});

/// Only the calibration part.
std::vector<CalibrationOutcome> computeCalibrations(const Scenario& scenario);

}  // namespace mmrel
