#pragma once
// Every bounding method's interval for the series and the parallel system, by name, with eta
// (Eq. 32: the reduction of the interval length against the wide bounds).
#include <string>
#include <vector>

#include "mmrel/core/lp_bounds.hpp"
#include "mmrel/core/system_bounds.hpp"

namespace mmrel {

struct NamedInterval {
  std::string method;  ///< wide, narrow, narrow_decreasing_pf, narrow_best_order, kounias, hunter, lp, lp3
  Interval interval;
  double eta = 0.0;  ///< Eq. 32 against the wide bounds, %
};

struct AllBounds {
  std::vector<NamedInterval> series, parallel;
  /// The narrowest interval of each system and its method.
  const NamedInterval& tightestSeries() const;
  const NamedInterval& tightestParallel() const;
};

/// P(E_i E_j E_k) = Phi3(-beta_i, -beta_j, -beta_k; rho) for i < j < k (the third-order information of lp3).
TripleProbabilities normalTripleProbabilities(const Eigen::VectorXd& beta, const Eigen::MatrixXd& rho);

/// Every method; `lp3` only when trivariate probabilities are given; the LP only for m <= 16.
AllBounds allBounds(const ComponentProbabilities& p, const TripleProbabilities* triples = nullptr);

}  // namespace mmrel
