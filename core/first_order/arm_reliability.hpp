#pragma once
// Reliability of one arm at a configuration (Section 2.2): the performance function g = delta - eps
// (Eq. 5, 6) with the position error eps = |e| under the first-order error model
// e = J (X - mu) ~ N(0, C), C = J Sigma J^T (J: randomInputJacobian, Sigma: the random model).
//
//  - fosm: the paper's method (Eq. 7-9) made well defined. Linearizing the norm at the mean is
//    degenerate (eps = 0 there, no gradient), so mu_rho = delta - E[eps] and sigma_rho = sd(eps) are
//    the exact moments of eps under the first-order model; beta = mu_rho / sigma_rho, Pf = Phi(-beta).
//  - linear_exact: Pf = P(|e| > delta) exactly for e ~ N(0, C), a weighted sum of chi-squares with
//    the eigenvalues of C as weights; beta is the generalized index -Phi^-1(Pf).
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/kinematics/arm.hpp"
#include "mmrel/core/kinematics/random_model.hpp"

namespace mmrel {

/// The first-order position error of an arm: its covariance and that covariance's eigenvalues.
struct FirstOrderError {
  Eigen::Matrix<double, 3, Eigen::Dynamic> jacobian;  ///< randomInputJacobian at the configuration
  Eigen::Matrix<double, 3, Eigen::Dynamic>
      scaled_jacobian;  ///< J diag(sigma): e = scaled_jacobian * u, u ~ N(0, I)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();   ///< C = J Sigma J^T, mm^2
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();  ///< of C, ascending, clamped at 0
};

FirstOrderError firstOrderError(const ArmModel& model, const RandomModel& random, const Eigen::VectorXd& q);

/// E|e| for e ~ N(0, diag(eigenvalues)): (1 / (2 sqrt(pi))) int_0^inf (1 - prod (1 + 2 l_i t)^-1/2) t^-3/2
/// dt, evaluated with t = s^2 by adaptive Gauss-Kronrod; relative error about 1e-13.
double expectedErrorNorm(const Eigen::Vector3d& eigenvalues);

/// P(|e| > delta) for e ~ N(0, diag(eigenvalues)), by the spherical decomposition
/// P = E_u[ Q_chi2_3(delta^2 / u' L u) ] over directions u (a 2-D adaptive Gauss-Kronrod integral of a
/// positive integrand, so relative accuracy holds far into the tail).
double errorNormExceedance(const Eigen::Vector3d& eigenvalues, double delta);

/// dPf/dl_i of errorNormExceedance for each eigenvalue l_i (in the order given): the same spherical
/// decomposition with the positive integrand f_chi2_3(delta^2 / q) delta^2 u_i^2 / q^2, q = u' L u.
Eigen::Vector3d errorNormExceedanceGradient(const Eigen::Vector3d& eigenvalues, double delta);

/// The same probability by an independent (cylindrical) decomposition: conditioning on the component
/// of the largest eigenvalue, P(l1 z1^2 + l2 z2^2 > c) = (2/pi) int_0^{pi/2} exp(-c / (2 (l1 cos^2 + l2
/// sin^2))). Used to cross-check errorNormExceedance.
double errorNormExceedanceCylindrical(const Eigen::Vector3d& eigenvalues, double delta);

/// One method's reliability index of an arm (FOSM's, or the linear-exact one of the first-order error):
/// the mean and standard deviation of the margin g, beta and the failure probability.
struct ReliabilityIndex {
  double mu_rho = 0.0;     ///< mean of g = delta - eps, mm
  double sigma_rho = 0.0;  ///< standard deviation of g, mm
  double beta = 0.0;       ///< reliability index
  double pf = 0.0;         ///< failure probability
};
/// The name before issue 29 (it is an index, not a sampled estimate).
using ReliabilityEstimate [[deprecated("use mmrel::ReliabilityIndex")]] = ReliabilityIndex;

/// Which tolerance drives an arm's linear-exact Pf: its derivative with respect to one input's sigma.
struct InputSensitivity {
  int input = 0;            ///< stacked index: a_1..a_n, d_1..d_n, clearance_1..clearance_n
  std::string name;         ///< "a2", "d4", "clearance3" (joints counted from 1)
  double sigma = 0.0;       ///< mm, or radians for a clearance
  double dpf_dsigma = 0.0;  ///< per mm, or per radian
  double elasticity = 0.0;  ///< (sigma / Pf) dPf/dsigma: Pf's relative change per relative change of sigma
};

/// A sensitivity in the scenario's units: sigma in mm, or in degrees for a clearance, and dPf per that
/// unit (the library works in radians).
struct SensitivityInUnits {
  double sigma = 0.0;
  double dpf_dsigma = 0.0;
  const char* unit = "mm";  ///< "mm" or "deg"
};
SensitivityInUnits inScenarioUnits(const InputSensitivity& sensitivity, int dof);

/// The stacked input's name: "a2", "d4", "clearance3".
std::string randomInputName(int input, int dof);

/// dPf/dsigma_k of the linear-exact Pf for every input with sigma > 0, in stacked order:
/// C = sum_k sigma_k^2 J_k J_k', so dPf/dsigma_k = 2 sigma_k J_k' G J_k with G = dPf/dC = V diag(dPf/dl) V'
/// (V the eigenvectors of C; errorNormExceedanceGradient).
std::vector<InputSensitivity> linearExactSensitivities(const FirstOrderError& error,
                                                       const RandomModel& random, double delta, double pf);

struct ArmReliability {
  FirstOrderError error;
  double delta = 0.0;
  double mean_error_mm = 0.0;  ///< E[eps]
  ReliabilityIndex fosm;
  ReliabilityIndex linear_exact;
};

/// Both estimates for one arm at configuration q (radians). Throws InputError for delta <= 0 or a bad
/// random model.
ArmReliability analyzeArmReliability(const ArmModel& model, const RandomModel& random,
                                     const Eigen::VectorXd& q, double delta);

/// Both estimates for any first-order position error e = scaled_jacobian u (an arm's, or a cell
/// follower's mismatch): FOSM on the exact moments of |e| and the linear-exact P(|e| > delta).
ArmReliability reliabilityOfError(FirstOrderError error, double delta);

}  // namespace mmrel
