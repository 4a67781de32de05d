#pragma once
// Second-order reliability at a design point: the osculating paraboloid's principal curvatures kappa_i
// enter Breitung's, Hohenbichler-Rackwitz's and Tvedt's formulas (form.hpp finds the design points and
// computes the curvatures, principalCurvatures).
#include <string>

#include <Eigen/Core>

namespace mmrel {

/// Second-order estimates at one design point. A formula whose square roots are not real
/// (1 + beta kappa_i <= 0 for Breitung and Tvedt, 1 + psi kappa_i <= 0 for Hohenbichler-Rackwitz, or
/// 1 + (beta + 1) kappa_i <= 0 for Tvedt's second term) is NaN; `note` says which and why.
struct SormResult {
  Eigen::VectorXd curvatures;  ///< the n - 1 principal curvatures kappa_i, ascending
  double breitung = 0.0;       ///< Phi(-beta) prod (1 + beta kappa_i)^-1/2
  double hohenbichler = 0.0;   ///< Phi(-beta) prod (1 + psi kappa_i)^-1/2, psi = phi(beta) / Phi(-beta)
  double tvedt = 0.0;          ///< Tvedt's three-term formula
  bool valid = false;          ///< all three formulas are defined
  std::string note;
};

/// The three SORM formulas for reliability index beta and principal curvatures kappa.
SormResult sormProbabilities(double beta, const Eigen::VectorXd& curvatures);

}  // namespace mmrel
