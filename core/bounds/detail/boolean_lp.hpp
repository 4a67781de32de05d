#pragma once
// The LP over the 2^m basic events (which of m components fail) by a primal-dual interior point method
// that uses the cube's structure: every row is an event set S (the basic events x that contain S:
// sum_{x ⊇ S} p_x = b_S), so the normal equations' matrix A D A' has the entries
// sum_{x ⊇ S ∪ T} d_x, all read off one superset-sum transform of d (m 2^m additions), and A v and
// A' y are such transforms too. An iteration costs that and one dense Cholesky factorization of the
// rows, not a product over 2^m columns; lp_bounds.cpp uses it for the LP with triples beyond the
// sizes its simplex handles quickly.
#include <cstdint>
#include <vector>

#include "mmrel/core/bounds/lp_bounds.hpp"
#include "mmrel/core/bounds/system_bounds.hpp"
#include "mmrel/core/bounds/system_structure.hpp"

namespace mmrel::detail {

struct BooleanLp {
  int m = 0;
  /// The rows' event sets as masks; rows[0] must be 0 (the empty set: sum_x p_x = 1).
  std::vector<std::uint32_t> rows;
  std::vector<double> b;     ///< per row: P(every component of S fails); b[0] = 1
  std::vector<double> cost;  ///< per basic event x (2^m of them): 1 where the system fails, else 0
};

/// The LP of lpBounds: rows for the empty set, the marginals, the pairs and (if given) the triples.
BooleanLp booleanLpOf(const ComponentProbabilities& p, const SystemStructure& structure,
                      const TripleProbabilities* triples);

struct BooleanLpBound {
  double value = 0.0;  ///< a certified bound: never inside the optimum (see booleanLpBound)
  int iterations = 0;
  bool converged = false;  ///< false: the method stalled (inconsistent data, or numerically hard)
  /// max_S |b_S - (A p)_S| / b_S at the last primal point: how far it is from having the rows' values.
  double primal_residual = 0.0;
};

/// The minimum (or maximum) of sum_x cost_x p_x over the distributions with the rows' probabilities,
/// bounded from outside: the dual objective at the interior point method's last dual point, made
/// feasible over every basic event by shifting the empty set's dual by the largest violation (weak
/// duality: a lower bound of the minimum, an upper bound of the maximum), evaluated in long double and
/// widened by a bound on its rounding error.
BooleanLpBound booleanLpBound(const BooleanLp& lp, bool maximize);

}  // namespace mmrel::detail
