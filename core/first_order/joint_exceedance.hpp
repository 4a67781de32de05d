#pragma once
// Joint failure probabilities of the first-order error model: for components whose position errors
// e_1, ..., e_k (each in R^3) are jointly Gaussian, P(|e_1| > delta, ..., |e_k| > delta).
//
// The errors of two components are correlated when they are the same arm at two configurations (the
// same random inputs) or when the arms' inputs are coupled (input_coupling c: input k of every arm is
// sqrt(c) Z_k + sqrt(1 - c) Z_ik). Components with no correlation factor: the probability is then the
// product of the marginals, exactly.
#include <array>
#include <cstddef>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/base/names.hpp"
#include "mmrel/core/first_order/arm_reliability.hpp"

namespace mmrel {

struct JointExceedanceOptions {
  double relative_tolerance = 1e-6;  ///< the error asked for, relative to the probability
  /// pairs: integrand evaluations (direction pairs of the product rules; or, for a pair without a joint
  /// density, cubature directions) per correlated pair
  std::size_t max_evaluations = 6'000'000;
  /// triples: integrand evaluations of the Laplace inversion (all its levels) per correlated triple; below
  /// the cost of its first two levels (0.2 to 7 million) the triple is estimated by quasi-Monte Carlo instead
  std::size_t max_triple_evaluations = 30'000'000;
  /// triples without a joint density: quasi-Monte Carlo points (16 shifted replicates)
  std::size_t qmc_points = 1 << 18;
  /// Empty if the options are usable, else which constraint is violated and by what value.
  Validation validationError() const;
};

enum class JointExceedanceStatus {
  kConverged,     ///< the relative tolerance was reached
  kNotConverged,  ///< the evaluation limit was reached first; relative_error says how far it got
};
constexpr std::array<Named<JointExceedanceStatus>, 2> nameTable(JointExceedanceStatus) {
  return {{{JointExceedanceStatus::kConverged, "converged"},
           {JointExceedanceStatus::kNotConverged, "not_converged"}}};
}

/// How a correlated group was integrated.
enum class JointExceedanceMethod {
  kProduct,           ///< no correlated group: the product of the marginals, exactly
  kProductRule,       ///< two blocks: product rules over both blocks' directions at rising levels
  kCubature,          ///< two blocks without a joint density: adaptive cubature over directions
  kQuasiMonteCarlo,   ///< three blocks without a joint density: shifted randomized QMC (16 replicates)
  kLaplaceInversion,  ///< three blocks: Laplace inversion of the joint moment generating function at rising
                      ///< levels
};
constexpr std::array<Named<JointExceedanceMethod>, 5> nameTable(JointExceedanceMethod) {
  return {{{JointExceedanceMethod::kProduct, "product"},
           {JointExceedanceMethod::kProductRule, "product_rule"},
           {JointExceedanceMethod::kCubature, "cubature"},
           {JointExceedanceMethod::kQuasiMonteCarlo, "quasi_monte_carlo"},
           {JointExceedanceMethod::kLaplaceInversion, "laplace_inversion"}}};
}

struct JointExceedance {
  double probability = 0.0;
  /// the error estimate relative to the probability (0 if exact): the larger of the last two differences
  /// between levels (product rules, Laplace inversion), the cubature's estimate, or the QMC standard error
  double relative_error = 0.0;
  std::size_t evaluations =
      0;  ///< integrand evaluations (product rules, inversion, cubature) or QMC points used
  JointExceedanceStatus status = JointExceedanceStatus::kConverged;
  JointExceedanceMethod method = JointExceedanceMethod::kProduct;
};

/// The correlated groups' results of one set of calls with the same options, by their covariance and
/// delta (the exact bits): a system's pair is then integrated once, not again in each of its triples that
/// holds it beside an independent third component. The results are those of a call without it, bit for
/// bit. Safe to share between threads.
class JointExceedanceMemo {
 public:
  std::optional<JointExceedance> find(const Eigen::MatrixXd& covariance, double delta) const;
  void insert(const Eigen::MatrixXd& covariance, double delta, const JointExceedance& result);

 private:
  static std::vector<double> keyOf(const Eigen::MatrixXd& covariance, double delta);
  mutable std::mutex mutex_;
  std::map<std::vector<double>, JointExceedance> results_;
};

/// P(|e_b| > delta for every block b) for e ~ N(0, covariance), covariance 3k x 3k (k = 1, 2 or 3 blocks
/// of 3; singular is fine). Blocks that are uncorrelated with all others factor out (errorNormExceedance
/// of their own covariance's eigenvalues). A correlated group is computed at rising levels until the last
/// two differences between levels are within relative_tolerance:
/// - a pair with a joint density in block polar coordinates: the radii in closed form along rays, the two
///   blocks' directions by product rules whose poles follow the integrand's peaks
///   (core/first_order/detail/block_polar_pair.hpp);
/// - three blocks with a joint density by Laplace inversion of the closed-form joint moment generating
///   function of the |e_b|^2: trapezoid rules on Bromwich lines near the saddle point, aliasing bounded by
///   Chernoff bounds, Euler summation (core/first_order/detail/laplace_inversion.hpp).
/// Otherwise a correlated group is split e = g + h into independent isotropic noise per block (whose
/// exceedance given h is closed form) and a Gaussian h of lower rank r; E_h[prod_b P(|h_b + g_b| > delta)]
/// is then, for a pair, an adaptive cubature over the directions of h (hcubature; r - 1 <= 4 dimensions)
/// with the radius by Gauss-Kronrod, and for three blocks a randomized quasi-Monte Carlo estimate shifted to
/// the integrand's peaks. Throws InputError for delta <= 0, a covariance that is not symmetric positive
/// semi-definite or has a singular block, or options that fail validationError(). `memo` (optional)
/// holds the correlated groups computed before with these options.
JointExceedance jointErrorNormExceedance(const Eigen::MatrixXd& covariance, double delta,
                                         const JointExceedanceOptions& options = {},
                                         JointExceedanceMemo* memo = nullptr);

/// The joint covariance of components' first-order errors, e_b = scaled_jacobian_b u_arm(b): blocks of
/// the same arm share every input (A_a A_b'); blocks of different arms share c A_a A_b' over the inputs
/// with the same index (extra inputs of a longer chain are private), as in the sampler.
Eigen::MatrixXd jointErrorCovariance(const std::vector<const FirstOrderError*>& errors,
                                     const std::vector<int>& arm_of, double coupling);

}  // namespace mmrel
