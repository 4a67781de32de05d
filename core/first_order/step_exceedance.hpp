#pragma once
// Two steps of one component along a task under the first-order error model: the position errors u
// (the earlier step) and w (the later) are jointly Gaussian, through the arm's link dimensions (the
// same at every step) and its clearances (the same, fresh, or AR(1)-correlated by the time model).
// Consecutive steps of a smooth path are nearly the same event, so P(|u| > delta, |w| > delta) is not
// to be had as P_u + P_w - P(union) or from the joint-exceedance integrals: the new failures of the
// later step, P(|u| <= delta < |w|), are integrated directly, as a positive integrand.
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/first_order/arm_reliability.hpp"

namespace mmrel {

struct StepPairOptions {
  std::size_t qmc_points = 1 << 13;  ///< directions per pair, over 16 shifted replicates
  /// Empty if usable, else the violated constraint and its value.
  Validation validationError() const;
};

struct StepPairExceedance {
  double both = 0.0;              ///< P(|u| > delta, |w| > delta)
  double only_later = 0.0;        ///< P(|u| <= delta < |w|): the later step's new failures
  double only_later_error = 0.0;  ///< standard error of only_later: 16 replicates of shifted QMC
  double both_error = 0.0;        ///< standard error of both
  int rank = 0;                   ///< of the joint covariance; 0 for two identical steps
};

/// The 6 x 6 covariance of (u, w) for the first-order errors of one arm at two configurations: the
/// link-dimension inputs are shared, and each clearance input at the later step has correlation
/// `clearance_correlation` with its value at the earlier one (TimeModel::carry: 1 fixed, 0 independent).
Eigen::Matrix<double, 6, 6> stepPairCovariance(const FirstOrderError& earlier, const FirstOrderError& later,
                                               double clearance_correlation);

/// Both probabilities for (u, w) ~ N(0, covariance), by the directional decomposition of its rank-r
/// factor (u, w) = L y, y ~ N(0, I_r) = R theta: along each direction the failures are radii beyond
/// delta / |L_u theta| (resp. |L_w theta|), so with Q_r the chi-square(r) survival,
///   both = E_theta[Q_r(delta^2 / min(|L_u theta|, |L_w theta|)^2)],
///   only_later = E_theta[max(0, Q_r(delta^2 / |L_w theta|^2) - Q_r(delta^2 / |L_u theta|^2))],
/// the directions drawn by randomized QMC from N(0, I) mixed with N(+-y*, I) at the later step's design
/// point y*. Deterministic. The QMC points are made once per integrator and serve every pair.
class StepPairIntegrator {
 public:
  /// Throws InputError for options that fail validationError().
  explicit StepPairIntegrator(const StepPairOptions& options = {});
  /// Throws InputError for delta <= 0 or a covariance that is not symmetric positive semi-definite.
  StepPairExceedance operator()(const Eigen::Matrix<double, 6, 6>& covariance, double delta) const;

  static constexpr int kReplicates = 16;
  static constexpr int kMixture = 3;  ///< N(0, I), N(y*, I), N(-y*, I)

 private:
  std::size_t per_replicate_ = 0;
  /// points_[r - 1]: for every replicate and mixture component, the standard normal points of rank r.
  std::vector<std::vector<double>> points_;
};

/// A one-off StepPairIntegrator(options)(covariance, delta).
StepPairExceedance stepPairExceedance(const Eigen::Matrix<double, 6, 6>& covariance, double delta,
                                      const StepPairOptions& options = {});

/// Q_r(x) = P(chi-square with r degrees of freedom > x), r = 1..6, in closed form.
double chiSquareSurvival(int r, double x);

}  // namespace mmrel
