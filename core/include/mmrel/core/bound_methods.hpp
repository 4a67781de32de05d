#pragma once
// Every bounding method's interval for the series and the parallel system, by name, with eta
// (Eq. 32: the reduction of the interval length against the wide bounds).
#include <optional>
#include <string>
#include <string_view>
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

/// Which methods `computeBounds` runs: the paper's wide and narrow bounds (with Ditlevsen over
/// orderings), or every method (Kounias, Hunter, LP; lp3 for 3 to kMaxLp3ReportComponents components).
enum class BoundsMethods { kClassic, kAll };
const char* toString(BoundsMethods methods);  ///< "classic", "all"
std::optional<BoundsMethods> parseBoundsMethods(std::string_view name);

/// The bounds of the series and the parallel system of components with these reliability indices
/// and correlations, by the normal model (Pf_i = Phi(-beta_i), P_ij by Eq. 28).
struct BoundsReport {
  BoundsMethods methods = BoundsMethods::kClassic;
  ComponentProbabilities probabilities;
  SeriesBounds series;
  ParallelBounds parallel;
  std::optional<AllBounds> every_method;  ///< with kAll
};

/// Throws InputError for a bad index or correlation matrix (naming it).
BoundsReport computeBounds(const Eigen::VectorXd& beta, const Eigen::MatrixXd& rho, BoundsMethods methods);

}  // namespace mmrel
