#pragma once
// The cell as built (docs/scenario.md, "The cell as built"), exactly: each calibration is estimated from
// the points the arms record when they touch them, r = p - e(q_touch) + n, where e(q) is the arm's exact
// tool-point error at its touch configuration with this sample's inputs and n the probe's noise; the
// estimates compose along the calibration tree (Eq. 23); each follower solves its nominal inverse
// kinematics for the Eq. 30 target through the estimated transform and the leader's reported (or sensed)
// pose; and its physical mismatch is m_i = pos(T_true(L, i) FK_i,actual(q_i)) - pos(A_L C_i^-1), with A_L
// the leader's actual tool pose and C_i the contact, both in the leader's true base frame.
//
// The random inputs are standard normals z, one per input of nonzero sigma (CellModel::inputs()):
// a sample of the cell is evaluateCell(model, z), and the first-order model differentiates the same map.
#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/base/names.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/kinematics/arm.hpp"
#include "mmrel/core/kinematics/ik.hpp"
#include "mmrel/core/kinematics/pose.hpp"
#include "mmrel/core/model/scenario.hpp"

namespace mmrel {

/// Where a random input of the cell acts: an arm's link dimension (the same at every pose of the arm in a
/// sample) or its clearance in the task, a clearance at a touch, the probe's noise at a touch, the leader
/// sensor's noise, or a given calibration pose's parameter.
enum class CellSource { kLink, kTaskClearance, kTouchClearance, kTouchNoise, kSensor, kPose };
constexpr std::array<Named<CellSource>, 6> nameTable(CellSource) {
  return {{{CellSource::kLink, "link"},
           {CellSource::kTaskClearance, "task_clearance"},
           {CellSource::kTouchClearance, "touch_clearance"},
           {CellSource::kTouchNoise, "touch_noise"},
           {CellSource::kSensor, "sensor"},
           {CellSource::kPose, "pose"}}};
}

/// One random input: sigma z with z a standard normal.
struct CellInput {
  CellSource source = CellSource::kLink;
  int arm = -1;          ///< the scenario arm (kLink, kTaskClearance, kTouchClearance, kTouchNoise)
  int calibration = -1;  ///< the scenario's calibration entry (kTouchClearance, kTouchNoise, kPose)
  int touch = -1;        ///< the touch of that entry (kTouchClearance, kTouchNoise)
  /// kLink: the stacked input [a_1..a_n, d_1..d_n]; the clearances: the joint; kTouchNoise, kSensor: the
  /// axis; kPose: the pose parameter [x, y, z, rx, ry, rz]
  int index = 0;
  double sigma = 0.0;      ///< mm; radians for clearances; a pose parameter in the pose's own mm or degrees
  bool first_arm = false;  ///< kTouchClearance, kTouchNoise: the entry's first arm (else its second)
};

/// A follower of the cell: the component (its arm as a follower), its nominal configuration (the
/// idealized cell's IK solution) and the leader's true transform to it.
struct CellFollower {
  ComponentId component;
  Eigen::VectorXd q_nominal;
  Transform true_transform = Transform::Identity();   ///< T_true(L, i), Eq. 23 over the true transforms
  Transform contact_inverse = Transform::Identity();  ///< C_i^-1
  /// The path of calibration entries from the leader to the follower: entry, and whether it is walked
  /// from its second frame to its first (its transform inverted).
  std::vector<std::pair<int, bool>> path;
};

/// The immutable model of a scenario's cell (Pinocchio's model / data split: CellWorkspace is the data).
class CellModel {
 public:
  /// Throws InputError if the scenario has no `cell`.
  CellModel(const Scenario& scenario, const SystemGeometry& geometry);

  const std::vector<CellInput>& inputs() const { return inputs_; }
  const std::vector<CellFollower>& followers() const { return followers_; }
  const Scenario& scenario() const { return scenario_; }
  const ArmModel& arm(int index) const { return arms_[static_cast<std::size_t>(index)]; }
  int leader() const { return leader_; }
  const Transform& reportedLeaderPose() const { return reported_leader_; }
  /// The true transform of a calibration entry: the method's estimate from the nominal points, or the pose.
  const Transform& trueTransform(int calibration) const {
    return true_transforms_[static_cast<std::size_t>(calibration)];
  }
  /// The arms of a calibration entry: its first and its second (scenario arm indices).
  const std::array<int, 2>& calibrationArms(int calibration) const {
    return calibration_arms_[static_cast<std::size_t>(calibration)];
  }

 private:
  void addInputs();
  void addFollowers(const SystemGeometry& geometry);

  Scenario scenario_;
  std::vector<ArmModel> arms_;
  int leader_ = -1;
  Transform reported_leader_ = Transform::Identity();  ///< R_L: nominal FK at the leader's actual angles
  std::vector<Transform> true_transforms_;
  std::vector<std::array<int, 2>> calibration_arms_;
  std::vector<CellInput> inputs_;
  std::vector<CellFollower> followers_;
};

/// One sample's state, allocated once per thread.
struct CellWorkspace {
  explicit CellWorkspace(const CellModel& model);
  std::vector<ArmDeviation> task;                       ///< [arm]: link deviations, task clearances
  std::vector<std::vector<ArmDeviation>> touch_first;   ///< [calibration][touch]: the first arm's
  std::vector<std::vector<ArmDeviation>> touch_second;  ///< [calibration][touch]: the second arm's
  std::vector<std::vector<Eigen::Vector3d>> noise_first, noise_second;  ///< [calibration][touch]
  std::vector<Pose6> pose_deviation;                                    ///< [calibration]
  Eigen::Vector3d sensor = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> recorded_first, recorded_second;
  std::vector<Transform> estimated;  ///< [calibration]
  std::vector<ArmData> data;         ///< [arm]
};

/// One sample's outcome: each follower's mismatch and commanded configuration, and how its IK went.
struct CellOutcome {
  std::vector<Eigen::Vector3d> mismatch;  ///< m_i, mm, in the leader's true base frame
  std::vector<Eigen::VectorXd> q;         ///< the commanded configurations
  int newton_iterations = 0;              ///< summed over the followers
  int closed_form = 0;                    ///< followers whose Newton steps did not converge on the branch
};

/// The cell at the inputs sigma z (z: standard normals, one per model.inputs()). Throws
/// UnreachablePoseError if a follower's target cannot be reached.
void evaluateCell(const CellModel& model, std::span<const double> z, CellWorkspace& workspace,
                  CellOutcome& out);

}  // namespace mmrel
