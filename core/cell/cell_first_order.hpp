#pragma once
// The first-order model of the cell as built: every follower's mismatch m_i is, to first order, linear
// in all the cell's random inputs (the leader's, the followers', every touch's, the probe's and the
// sensor's noise, the pose sigmas), m = J z with z standard normal, so the followers' mismatches are
// jointly Gaussian with covariance J J'. From it: each follower's linear-exact and FOSM Pf (as for an
// arm), the joint probabilities of the followers (the first-order model's joint-exceedance machinery),
// the share of each source in tr Cov(m_i), and the correlations.
//
// J is the derivative of the exact map (evaluateCell) at z = 0, by central differences of step
// kCellJacobianStep in z: the estimators' Jacobians with respect to their recorded points, Eq. 23, Eq.
// 30 and the followers' IK all enter through the map itself.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/bounds/bound_methods.hpp"
#include "mmrel/core/cell/cell_model.hpp"
#include "mmrel/core/first_order/arm_reliability.hpp"
#include "mmrel/core/first_order/joint_exceedance.hpp"

namespace mmrel {

/// The central-difference step in units of each input's sigma: the truncation error (h^2 times the
/// third derivative) and the IK's 1e-9 mm tolerance over 2h both stay near 1e-6 of an entry.
inline constexpr double kCellJacobianStep = 1e-3;

/// The groups of tr Cov(m_i) (the variance shares' keys): an arm's link dimensions and task clearances
/// count with the arm (`leader`, `follower` for the follower's own, `other_followers`), although they act
/// at its touches too; `touches.<first>-<second>` the touch clearances of that calibration; `noise` the
/// probe's; `sensor` a sensed leader's; `pose` the pose sigmas.
struct CellVarianceShare {
  double leader = 0.0, follower = 0.0, other_followers = 0.0, noise = 0.0, sensor = 0.0, pose = 0.0;
  std::map<std::string, double> touches;  ///< "R1-R2" -> share
};

struct CellFirstOrderModel {
  Eigen::MatrixXd jacobian;    ///< 3k x inputs: d m / d z at z = 0, followers stacked in order
  Eigen::MatrixXd covariance;  ///< 3k x 3k, mm^2
  /// [calibration entry]: the covariance of its estimate's pose [x, y, z, a, b, c] (mm, degrees), 6 x 6;
  /// zero for an exact pose.
  std::vector<Eigen::Matrix<double, 6, 6>> transform_covariance;
  Eigen::MatrixXd correlation;  ///< of the stacked mismatch components (0 where a component has no variance)
  std::vector<ComponentId> components;    ///< the followers, in CellModel::followers() order
  std::vector<ArmReliability> followers;  ///< FOSM and linear-exact, per follower
  std::vector<CellVarianceShare> shares;  ///< per follower
  /// P(both fail) of each follower pair, k x k (the diagonal: the linear-exact Pf), and the failure
  /// indicators' correlation (NaN where a Pf is 0 or 1).
  Eigen::MatrixXd pair_pf, indicator_correlation;
  /// P(every follower fails), for up to 3 followers (the joint-exceedance machinery's reach).
  std::optional<double> parallel_pf;
  /// The parallel figure's bounds by every method from the model's marginals and pairs (the paper's
  /// methods on the cell's own probabilities), the widest first; empty where a pair is NaN.
  std::vector<NamedInterval> parallel_bounds;
  double relative_error = 0.0;  ///< the joint probabilities' largest stated error, relative
  /// Why a joint probability is NaN: the machinery needs a joint density, which followers driven by
  /// the leader's errors alone do not have (the rotation about the line through both grasp points moves
  /// neither's mismatch apart from the other's).
  std::string note;
};

/// The cell's first-order model at delta. Throws InputError for delta <= 0.
CellFirstOrderModel cellFirstOrderModel(const CellModel& model, double delta,
                                        const JointExceedanceOptions& options = {});

}  // namespace mmrel
