#pragma once
// Failure-probability intervals of a system of m components from their failure probabilities P_i
// and pairwise joint failure probabilities P_ij (Section 3.1 and 3.3).
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace mmrel {

struct Interval {
  double lower = 0.0;
  double upper = 0.0;
  double length() const { return upper - lower; }
  bool contains(double p) const { return lower <= p && p <= upper; }
};

/// The information the bounds use: P_i and the symmetric matrix of P_ij (diagonal = P_i).
struct ComponentProbabilities {
  Eigen::VectorXd pf;
  Eigen::MatrixXd pf_pair;
  /// True when every pairwise correlation is >= 0: then P_ij >= P_i P_j and the product bounds hold.
  bool nonnegative_correlation = true;
  void validate() const;
};

/// Builds the probabilities of the FOSM model: P_i = Phi(-beta_i), P_ij = Phi2(-beta_i, -beta_j; rho_ij) (Eq.
/// 28). Throws InputError for non-finite beta, rho outside [-1, 1], a rho matrix that is not a correlation
/// matrix (not symmetric, unit diagonal, positive semi-definite), or no component.
ComponentProbabilities normalComponentProbabilities(const Eigen::VectorXd& beta, const Eigen::MatrixXd& rho);

/// A common rho for every pair, as an m x m matrix.
Eigen::MatrixXd commonCorrelation(int m, double rho);
/// Throws InputError naming the entry if rho is not a valid correlation matrix.
void validateCorrelationMatrix(const Eigen::MatrixXd& rho, const std::string& name = "rho");

/// Ditlevsen's bounds over component orderings: the largest Eq. 17 lower bound and the smallest Eq. 18
/// upper bound, each with its ordering. Exhaustive for m <= 8; beyond, the decreasing-P_i order improved
/// by moving single components to other positions while that helps (at most m^2 rounds).
/// The budget of the best-ordering search beyond kExhaustiveOrderLimit components, in pair terms
/// P_ij read (one trial ordering reads m (m - 1)): about a second here.
inline constexpr std::uint64_t kBestOrderPairTermBudget = 200'000'000;
inline constexpr int kExhaustiveOrderLimit = 8;  ///< every ordering is tried up to this m

struct DitlevsenOrdering {
  Interval bounds;
  std::vector<int> lower_order, upper_order;
  bool exhaustive = true;
  bool stopped_at_budget = false;  ///< the local search ended at kBestOrderPairTermBudget
};

struct SeriesBounds {
  Interval wide;                  ///< Eq. 15 (Cornell); product form of Eq. 13 only for rho >= 0
  Interval narrow;                ///< Eq. 17 and Eq. 18 (Ditlevsen) in the given order
  Interval narrow_decreasing_pf;  ///< the same in the order of decreasing P_i
  std::vector<int> decreasing_order;
  Interval narrow_best_order;   ///< Eq. 17 maximized and Eq. 18 minimized over orderings
  std::vector<int> best_order;  ///< the ordering of the lower bound (component indices)
  bool best_order_exhaustive = true;
  bool best_order_stopped_at_budget = false;  ///< the heuristic search ended at its budget
  bool wide_uses_product = true;  ///< false when some rho < 0: upper bound min(1, sum P_i) instead
  std::string note;
};

struct ParallelBounds {
  Interval wide;                   ///< Eq. 26
  Interval narrow;                 ///< Eq. 27
  bool lower_uses_product = true;  ///< false when some rho < 0: lower bound max(0, sum P_i - (m - 1))
  /// With two components P(E1 E2) = P_12 is known exactly; the narrow upper bound equals it.
  bool narrow_upper_is_exact = false;
  double exact = -1.0;  ///< P_12 when narrow_upper_is_exact, else -1
  std::string note;
};

/// Eq. 17, Ditlevsen's lower bound for the order `order`.
double ditlevsenLower(const ComponentProbabilities& p, const std::vector<int>& order);
/// Eq. 18 read with max over j < i (the reading that reproduces the paper's number).
double ditlevsenUpper(const ComponentProbabilities& p, const std::vector<int>& order);

DitlevsenOrdering ditlevsenBestOrder(const ComponentProbabilities& p);
SeriesBounds seriesBounds(const ComponentProbabilities& p);
ParallelBounds parallelBounds(const ComponentProbabilities& p);

/// Eq. 32 / Eq. 33: (L_reference - L_other) / L_reference * 100 %, the relative reduction of the
/// interval length. Returns NaN when the reference length is 0.
double lengthReductionPercent(const Interval& reference, const Interval& other);

/// The paper's rounded form of Eq. 32/33: both lengths rounded to 3 significant digits first (Table 5).
double lengthReductionPercentRounded(const Interval& reference, const Interval& other);

}  // namespace mmrel
