#pragma once
// A whole multi-manipulator system as described (a scenario file, docs/scenario.md, read and validated by
// core/io/scenario.hpp): robot types, arms, correlation, calibrations, the leader and its contacts, the
// general system and the time model.
#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/bounds/system_structure.hpp"
#include "mmrel/core/kinematics/arm.hpp"
#include "mmrel/core/kinematics/calibration.hpp"
#include "mmrel/core/kinematics/pose.hpp"
#include "mmrel/core/kinematics/random_model.hpp"
#include "mmrel/core/kinematics/trajectory.hpp"
#include "mmrel/core/model/component.hpp"
#include "mmrel/core/model/system.hpp"

namespace mmrel {

/// The largest magnitude of a length in a scenario (DH a and d, their sigmas, tool, poses and points):
/// 1000 km, far beyond any robot, and small enough that squares and covariances of sums of lengths stay
/// finite (a sigma of 1e200 mm made the error covariance infinite).
inline constexpr double kMaxLengthMm = 1e9;
/// The largest clearance sigma: 90 deg, the sampler's range (its exact argument reduction), checked on
/// load so that the error names the field.
inline constexpr double kMaxClearanceSigmaDeg = 90.0;
/// The most touches of one calibration entry: the cell's first-order model evaluates the whole cell
/// twice per random input, and every touch adds inputs, so its cost grows as the square of the touches.
inline constexpr std::size_t kMaxTouchesPerCalibration = 64;

/// A robot type: DH chain, random model and tool. Angles in radians, lengths in mm.
struct RobotSpec {
  std::string name;
  std::vector<DhLink> links;
  RandomModel random;
  Pose6 tool{};  ///< mm and degrees, as in the file
  ArmModel model() const { return ArmModel(links, transformFromPose(tool)); }
};

/// One arm of the system: a robot type placed in its own base frame at a desired configuration.
struct ArmSpec {
  std::string name;
  std::string robot;
  Eigen::VectorXd q;  ///< desired joint angles, radians
  /// The arm's path along the task (`trajectory`); without one it holds q at every step.
  std::optional<Trajectory> trajectory;
};

struct CorrelationSpec {
  /// kDerived: rho_ij = corr(g_i, g_j) under the first-order model (derivedCorrelation); kImplied: the
  /// normal-copula rho that reproduces the first-order model's P_ij through Phi2 with the linear-exact
  /// indices (impliedCorrelation), so Eq. 28 gives the model's pair probabilities.
  enum class Kind { kCommon, kMatrix, kDerived, kImplied };
  Kind kind = Kind::kDerived;
  double rho = 0.0;             ///< kCommon: every pair
  Eigen::MatrixXd matrix;       ///< kMatrix: m x m, in arm order
  double input_coupling = 0.0;  ///< common-cause weight c in [0, 1) of the sampled model
};

/// How the scenario gives the paper's rho: "given" (one number), "matrix", "derived" (from
/// input_coupling), "implied" (from the first-order model's P_ij): the reports' correlation source.
constexpr std::array<Named<CorrelationSpec::Kind>, 4> nameTable(CorrelationSpec::Kind) {
  using Kind = CorrelationSpec::Kind;
  return {{{Kind::kCommon, "given"},
           {Kind::kMatrix, "matrix"},
           {Kind::kDerived, "derived"},
           {Kind::kImplied, "implied"}}};
}

/// One calibration: measured point pairs, or a given pose T_first^second.
struct CalibrationSpec {
  std::string first, second;
  std::vector<Eigen::Vector3d> points_in_first, points_in_second;
  std::optional<Pose6> pose;
  /// The cell as built (`touch_q_first`, `touch_q_second`): the joint angles (radians) at which the arms
  /// touched each point, one configuration per point. The points are then their nominal tool points.
  std::vector<Eigen::VectorXd> touch_q_first, touch_q_second;
  /// `pose_sigma` (under `cell`, with a pose): independent normals on the pose's parameters, [x, y, z
  /// (mm), rx, ry, rz (deg)]; without it a given pose is exact.
  std::optional<Pose6> pose_sigma;
  bool touched() const { return !touch_q_first.empty(); }

  /// From point pairs: the two-point method (the paper's, the default for 2 pairs), least squares
  /// (a rotation about z, the default for more pairs) or Umeyama's (full 6-DOF, >= 3 pairs); kGiven
  /// with a pose.
  CalibrationMethod method = CalibrationMethod::kGiven;
};

struct LeaderSpec {
  std::string arm;
  Eigen::VectorXd q_actual;  ///< radians
  /// The leader's actual path along the task (`leader.trajectory`): the followers track it.
  std::optional<Trajectory> trajectory;
};

/// The cell's arms' clearances at the poses they visit: drawn afresh at every touch and in the task, or
/// once per sample (a systematic offset).
enum class TouchClearance { kFresh, kShared };
constexpr std::array<Named<TouchClearance>, 2> nameTable(TouchClearance) {
  return {{{TouchClearance::kFresh, "fresh"}, {TouchClearance::kShared, "shared"}}};
}

/// What the followers aim at: the leader's reported pose (its nominal forward kinematics at its actual
/// joint angles), or its actual pose as an external sensor measures it.
enum class LeaderPoseSource { kReported, kSensed };
constexpr std::array<Named<LeaderPoseSource>, 2> nameTable(LeaderPoseSource) {
  return {{{LeaderPoseSource::kReported, "reported"}, {LeaderPoseSource::kSensed, "sensed"}}};
}

/// The scenario's `cell` (docs/scenario.md): the cell as built, whose calibrations the arms record
/// themselves by touching points, and whose followers aim at the leader's reported (or sensed) pose.
struct CellSpec {
  double touch_noise_sigma = 0.0;  ///< `touch.noise_sigma`, mm: the probe's contact error per axis
  TouchClearance touch_clearance = TouchClearance::kFresh;  ///< `touch.clearance`
  LeaderPoseSource leader = LeaderPoseSource::kReported;    ///< `leader`
  double sensor_sigma = 0.0;  ///< `leader.sensed.sigma`, mm per axis of the sensed position
};

struct Scenario {
  std::string name;
  std::string source;  ///< where it was read from: the file path, or "embedded:paper-section-4"
  double delta = 0.0;  ///< radius of the permissible region, mm (Eq. 6)
  std::map<std::string, RobotSpec> robots;
  std::vector<ArmSpec> arms;
  CorrelationSpec correlation;
  std::vector<CalibrationSpec> calibration;
  std::optional<LeaderSpec> leader;
  std::map<std::string, Pose6> contacts;  ///< follower name -> printed T_p1^pi
  /// A general system besides the series and parallel ones (docs/scenario.md, "system"): SystemKind
  /// kGeneral over arms at their desired configurations and followers (an arm may be both, "R2" and
  /// "R2'"), its components distinct and in order of first appearance.
  std::optional<System> system;
  TimeModel time_model;          ///< how the clearances behave along a task
  std::optional<CellSpec> cell;  ///< the cell as built (`cell`); without it the cell is idealized

  /// Whether some arm or the leader has a trajectory (the scenario describes a task).
  bool hasTask() const;
  /// The task's steps (s): the one time grid every trajectory shares (empty without a task).
  const std::vector<double>& taskTimes() const;
  /// An arm's configuration at a step of the task: its trajectory's, or q without one.
  const Eigen::VectorXd& configurationAt(int arm, std::size_t step) const;
  /// The leader's actual configuration at a step (its trajectory's, or q_actual); needs a leader.
  const Eigen::VectorXd& leaderConfigurationAt(std::size_t step) const;

  const RobotSpec& robotOf(const ArmSpec& arm) const { return robots.at(arm.robot); }
  /// Index of the arm with that name, or -1.
  int armIndex(const std::string& name) const;
  /// How scenario files and reports name a component: the arm's name ("R2"), with a prime for a
  /// follower ("R2'"). The one place that writes the prime; parseScenario is the one that reads it.
  std::string componentName(const ComponentId& component) const;
  /// The name of a component's arm ("R2" for both R2 and the follower R2').
  const std::string& armName(const ComponentId& component) const;
  bool hasLeaderFollower() const { return leader.has_value(); }
};

}  // namespace mmrel
