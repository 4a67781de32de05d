#pragma once
// P(|e_b|^2 > a for every block b), a = delta^2, for jointly Gaussian 3-D errors e_1, ..., e_k (k <= 3,
// a positive definite covariance), by inverting the joint moment generating function of Q_b = |e_b|^2,
//   E[exp(sum_b s_b Q_b)] = det(I - 2 Sigma S)^(-1/2),  S = diag(s_b I_3),
// which is closed form. Each block's indicator is a Bromwich integral along a vertical line,
//   1{Q > a}  =  (1 / 2 pi i) int_{c + iR} e^{s (Q - a)} ds / s    (c > 0: the survival side),
//   1{Q <= a} = -(1 / 2 pi i) int_{c + iR} e^{s (Q - a)} ds / s    (c < 0: the distribution side),
// so a probability is a k-dimensional integral over the lines' imaginary parts omega.
//
// - Trapezoid rule. With step pi / (l_b a) in omega_b, Poisson summation makes the rule's error exactly the
//   aliases e^{c . n T} P(thresholds a + n T) / P for integer vectors n != 0, with periods T_b = 2 l_b a. The
//   real parts c_b and the l_b are chosen so that Chernoff bounds of the aliases stay below a relative
//   `alias`; near the integrand's saddle point, so that the terms of the sum cancel little and the result is
//   accurate relative to the probability far into the tail (Abate and Whitt 1995; several dimensions:
//   Choudhury, Lucantoni and Whitt 1994).
// - Euler summation. In each of the l_b residue classes of the nodes the factor e^{-i omega a} alternates in
//   sign, and the slowly decaying sums are accelerated by binomial averages of their partial sums.
// - Sides. A block whose constraint is almost implied by the others would need a long period on the
//   survival side; it goes to the distribution side by inclusion-exclusion, 1{Q > a} = 1 - 1{Q <= a}, and
//   so does every block in the bulk (probabilities above 1e-3). Lower-dimensional terms of one block are
//   closed form (errorNormExceedance).
// - No branch tracking. P - 2S (P the precision) is complex symmetric with a positive definite Hermitian
//   part P - 2 Re S, so every pivot of its LDL' factorization has a positive real part, and det^(-1/2) is
//   the product of the pivots' principal square roots. Eliminating block by block, an inner node costs one
//   3 x 3 factorization of the outer nodes' Schur complement.
#include <complex>
#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace mmrel::detail {

/// One refinement level: Euler summation over `terms` + `average` alternating terms per residue class
/// (the binomial average of the last average + 1 partial sums), aliases below `alias` (relative).
struct InversionLevel {
  int terms = 12;
  int average = 12;
  double alias = 1e-10;
};

/// P(Q_b > a or Q_b <= a, by block) of a sub-vector of the errors: one term of the inclusion-exclusion.
class OrthantProblem {
 public:
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1>;
  struct Contour {
    Vector real_parts;         ///< c_b
    std::vector<int> periods;  ///< l_b: period 2 l_b a, step pi / (l_b a)
  };

  /// covariance 3k x 3k positive definite; distribution_side[b]: block b is Q_b <= a.
  OrthantProblem(const Eigen::MatrixXd& covariance, double threshold, std::vector<bool> distribution_side);

  int blocks() const { return k_; }
  /// The same problem without block b.
  OrthantProblem withoutBlock(int b) const;
  /// The saddle point of the integrand on the real lines and log of the probability's saddle-point
  /// estimate; nullopt if the search fails.
  std::optional<std::pair<Vector, double>> saddle() const;
  /// The cheapest contour (product of the l_b) whose aliases stay below level.alias times the target
  /// (log_target: log of the probability the error is relative to); nullopt if none within 64 periods.
  std::optional<Contour> contour(const InversionLevel& level, double log_target) const;
  /// Integrand evaluations of integrate(contour, level).
  static std::size_t evaluations(const Contour& contour, const InversionLevel& level);
  /// The probability by the trapezoid rule with Euler summation on the contour.
  double integrate(const Contour& contour, const InversionLevel& level) const;

 private:
  using ComplexMatrix = Eigen::Matrix<std::complex<double>, Eigen::Dynamic, Eigen::Dynamic, 0, 9, 9>;
  struct Sum;
  bool logIntegrand(const Vector& c, double& value, Vector* gradient, Eigen::MatrixXd* hessian) const;
  double logMgf(const Vector& c) const;
  std::vector<std::pair<double, double>> chernoffProfile(const Vector& c, int b,
                                                         double log_probability) const;
  std::optional<Contour> contourWithin(const Vector& saddle_point, double log_probability, double log_alias,
                                       const Vector& log_dropped) const;
  std::complex<double> sumFrom(int d, const ComplexMatrix& schur, std::complex<double> log_factor,
                               const Sum& sum) const;
  std::complex<double> node(int d, double omega, const ComplexMatrix& schur, std::complex<double> log_factor,
                            const Sum& sum) const;
  double sign(int b) const { return distribution_[static_cast<std::size_t>(b)] ? -1.0 : 1.0; }

  int k_ = 0;
  double a_ = 0.0;
  std::vector<bool> distribution_;
  Eigen::MatrixXd covariance_, precision_;
  double log_det_precision_ = 0.0;
};

/// The joint survival of all k blocks as a signed sum of OrthantProblems and closed-form terms.
class JointSurvivalInversion {
 public:
  /// nullopt if the covariance is not positive definite (no joint density) or a saddle point fails.
  static std::optional<JointSurvivalInversion> make(const Eigen::MatrixXd& covariance, double delta);
  /// The refinement levels, ascending.
  static const std::vector<InversionLevel>& levels();
  /// The probability at a level and the integrand evaluations it took; nullopt if a contour cannot be
  /// placed or the result is not finite.
  struct Plan {
    std::vector<OrthantProblem::Contour> contours;  ///< one per term with a problem, in order
    std::size_t evaluations = 0;                    ///< the integrand evaluations integrate() takes
  };
  /// The contours of every term at a level; nullopt if one cannot be placed.
  std::optional<Plan> plan(const InversionLevel& level) const;
  /// The probability on a level's plan; nullopt if it is not finite.
  std::optional<double> integrate(const Plan& plan, const InversionLevel& level) const;

 private:
  struct Term {
    double sign = 1.0;
    double closed_form = 1.0;  ///< the term's value when it has no problem
    std::optional<OrthantProblem> problem;
  };
  JointSurvivalInversion() = default;

  std::vector<Term> terms_;
  double log_estimate_ = 0.0;  ///< the saddle-point estimate the aliases are relative to
};

}  // namespace mmrel::detail
