#pragma once
// The exact (nonlinear) limit state of one arm at a configuration and its FORM / SORM analysis.
//
// arm_reliability.hpp evaluates g = delta - |e| (Eq. 5, 6) under the first-order error model
// e = J (X - mu). Here e is the exact tool-point displacement p(X) - p(mu) of the forward kinematics
// (Eq. 2) with the deviated DH parameters, so the analysis sees the nonlinearity in the joint clearances.
// The standard space covers the active inputs only, those with sigma > 0:
//   X = mu + sigma u,  g(u) = delta - |p(X) - p(mu)|,  failure where g <= 0.
// In u-space the safe domain is a tube around the subspace {J diag(sigma) u = 0} (an elliptic cylinder
// for the linear model): its nearest points +-(delta / s_1) v_1 are two mirror-image design points, and
// +-(delta / s_k) v_k, k = 2, 3, are saddle points of |u| on the limit surface (s_k, v_k: singular values
// and right singular vectors of J diag(sigma)).
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/form/form.hpp"
#include "mmrel/core/kinematics/arm.hpp"
#include "mmrel/core/kinematics/random_model.hpp"

namespace mmrel {

/// g(u) = delta - |p(mu + sigma u) - p(mu)| over the active inputs. Immutable; every evaluation works in
/// the caller's workspace, so one instance serves several threads with one ArmData each.
class ArmLimitState final : public LimitState {
 public:
  /// Throws InputError for a bad random model, q of the wrong size or not finite, delta not finite and
  /// > 0, or no input with sigma > 0.
  ArmLimitState(const ArmModel& model, const RandomModel& random, const Eigen::VectorXd& q, double delta);

  /// The number of active inputs: the dimension of the standard space.
  int dimension() const override { return static_cast<int>(active_inputs_.size()); }
  /// The LimitState interface: an ArmData and a vector per worker.
  std::unique_ptr<LimitStateWorkspace> makeWorkspace() const override;
  double value(std::span<const double> u, LimitStateWorkspace& workspace) const override;
  bool hasGradient() const override { return true; }
  void gradient(std::span<const double> u, LimitStateWorkspace& workspace,
                std::span<double> out) const override;
  /// Indices of the active inputs in the stacked order [a_1..a_n, d_1..d_n, zeta_1..zeta_n].
  const std::vector<int>& activeInputs() const { return active_inputs_; }
  /// Their standard deviations, in the same order (mm and radians).
  const Eigen::VectorXd& activeSigma() const { return active_sigma_; }
  const ArmModel& model() const { return model_; }
  const Eigen::VectorXd& q() const { return q_; }
  double delta() const { return delta_; }
  /// p(mu): the nominal tool-point position at q, mm.
  const Eigen::Vector3d& nominalPosition() const { return nominal_position_; }

  /// The deviations of all 3n inputs for standard coordinates u (zero for the inactive inputs).
  ArmDeviation deviation(const Eigen::VectorXd& u) const;
  /// e(u) = p(mu + sigma u) - p(mu), mm. Leaves `data` at the deviated frames.
  Eigen::Vector3d positionError(const Eigen::VectorXd& u, ArmData& data) const;
  /// g(u) = delta - |e(u)|, mm.
  double value(const Eigen::VectorXd& u, ArmData& data) const;
  /// dg/du = -(e / |e|)^T J(X) diag(sigma), J = randomInputJacobian at the deviated frames (its columns
  /// are the exact partial derivatives there), active columns only. g is not differentiable where e = 0
  /// (at u = 0 among others); there the gradient returned is -s_1 v_1, the steepest of the directional
  /// derivatives of g: |e| grows fastest along the leading right singular vector v_1 of J diag(sigma),
  /// with slope s_1 (the sign of v_1 is the SVD's).
  Eigen::VectorXd gradient(const Eigen::VectorXd& u, ArmData& data) const;

 private:
  void checkSize(const Eigen::VectorXd& u) const;

  ArmModel model_;
  RandomModel random_;
  Eigen::VectorXd q_;
  double delta_;
  std::vector<int> active_inputs_;
  Eigen::VectorXd active_sigma_;
  Eigen::Vector3d nominal_position_;
};

struct ArmFormAnalysis {
  FormResult form;
  /// The first-order stationary points used as starts: +-(delta / s_k) v_k for each non-zero s_k.
  std::vector<Eigen::VectorXd> starts;
  Eigen::VectorXd singular_values;  ///< s_k of J diag(sigma) over the active inputs, descending, mm
  std::vector<int> active_inputs;   ///< as ArmLimitState::activeInputs()
};

/// Multi-point FORM / SORM of the exact limit state of one arm at q (radians) for the permissible radius
/// delta (mm), started at the first-order stationary points. Throws InputError as ArmLimitState (naming
/// "delta" or "q" and the value) and for invalid options.
ArmFormAnalysis analyzeArmForm(const ArmModel& model, const RandomModel& random, const Eigen::VectorXd& q,
                               double delta, const FormOptions& options = {});

}  // namespace mmrel
