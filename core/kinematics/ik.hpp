#pragma once
// Inverse kinematics: closed form (Pieper) for 6R arms with a spherical wrist, every branch; damped
// least squares for any other arm. An unreachable pose throws UnreachablePoseError, never a NaN.
#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/base/names.hpp"
#include "mmrel/core/kinematics/arm.hpp"
#include "mmrel/core/kinematics/pose.hpp"

namespace mmrel {

struct IkOptions {
  /// A solution is accepted when FK reaches the target within these tolerances.
  double position_tolerance_mm = 1e-9;
  double orientation_tolerance_rad = 1e-11;
  /// Damped-least-squares iterations per start, the damping factor (mm), and the number of starts
  /// beyond the reference configuration (deterministic pseudo-random configurations).
  int max_iterations = 300;
  double damping_mm = 1.0;
  int extra_starts = 64;
  /// Orientation error is weighted by this length (mm per radian) against position error.
  double orientation_weight_mm = 300.0;

  /// The violated constraint: tolerances, damping and weight finite and > 0, iterations >= 1, starts >= 0.
  Validation validationError() const;
};

enum class IkMethod { kClosedForm, kNumerical };
constexpr std::array<Named<IkMethod>, 2> nameTable(IkMethod) {
  return {{{IkMethod::kClosedForm, "closed-form"}, {IkMethod::kNumerical, "numerical"}}};
}

struct IkSolution {
  Eigen::VectorXd q;  ///< radians
  PoseDifference residual;
};

struct IkResult {
  IkMethod method = IkMethod::kClosedForm;
  std::vector<IkSolution> solutions;  ///< every distinct solution found
  int chosen = -1;                    ///< index of the one nearest the reference configuration
  const IkSolution& best() const { return solutions[static_cast<std::size_t>(chosen)]; }
};

/// True when the arm has the structure the closed form handles: six revolute joints, a spherical
/// wrist (a_4 = a_5 = d_5 = a_6 = 0, |alpha_4| = |alpha_5| = 90 deg) and a shoulder with
/// |alpha_1| = 90, alpha_2 = 0, |alpha_3| = 90 deg, a_2 != 0 (the paper's arm, PUMA- and KUKA-like arms).
bool hasClosedFormIk(const ArmModel& model);

/// Every closed-form solution (up to 8) that reaches the tool pose `target`; empty if unreachable.
/// Requires hasClosedFormIk(model). q_hint resolves the free angle at a singularity.
std::vector<IkSolution> closedFormIk(const ArmModel& model, const Transform& target,
                                     const Eigen::VectorXd* q_hint = nullptr, const IkOptions& options = {});

/// Which of the closed form's up to 8 solutions a configuration is: the shoulder (the wrist centre in
/// front of axis 1 or behind it), the elbow (theta_3 above or below its straight-arm angle) and the wrist
/// (the sign of sin theta_5), each +1 or -1.
struct IkBranch {
  int shoulder = 1, elbow = 1, wrist = 1;
  friend bool operator==(const IkBranch&, const IkBranch&) = default;
};

/// The branch of configuration q (radians) of an arm with hasClosedFormIk(model).
IkBranch ikBranchOf(const ArmModel& model, const Eigen::VectorXd& q);

/// Damped least squares (Levenberg-Marquardt) from q_start; nullopt if it does not converge.
std::optional<IkSolution> numericalIk(const ArmModel& model, const Transform& target,
                                      const Eigen::VectorXd& q_start, const IkOptions& options = {});

/// Every solution found (closed form where the arm allows, else numerical from many starts) and the
/// one nearest q_reference (angles shifted by multiples of 2 pi to lie nearest the reference).
/// Throws UnreachablePoseError if none reaches the target.
IkResult inverseKinematics(const ArmModel& model, const Transform& target, const Eigen::VectorXd& q_reference,
                           const IkOptions& options = {});

/// Joint-space distance with each difference wrapped to (-pi, pi].
double jointDistance(const Eigen::VectorXd& lhs, const Eigen::VectorXd& rhs);

}  // namespace mmrel
