#pragma once
// The random inputs of one arm (Table 2 and Eq. 3): normally distributed link lengths a_i and
// offsets d_i around their nominal DH values, and zero-mean joint clearances zeta_i.
#include <Eigen/Core>

#include "mmrel/core/kinematics/arm.hpp"

namespace mmrel {

/// Standard deviations of the 3n random inputs of an arm, in the order of randomInputJacobian:
/// [a_1..a_n (mm), d_1..d_n (mm), zeta_1..zeta_n (radians)]. Means are the nominal DH values and 0.
struct RandomModel {
  Eigen::VectorXd sigma_a;
  Eigen::VectorXd sigma_d;
  Eigen::VectorXd sigma_clearance;

  /// Throws InputError naming the violated constraint (size, finiteness, sign).
  void validate(int dof) const;
  /// The 3n standard deviations in Jacobian column order.
  Eigen::VectorXd stackedSigma() const;
};

}  // namespace mmrel
