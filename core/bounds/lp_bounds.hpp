#pragma once
// Linear-programming bounds (Song and Der Kiureghian, 2003): the probabilities of the 2^m basic
// events (which components fail) are the variables; the known marginal, pairwise and optionally
// trivariate probabilities are equality constraints; the minimum and maximum of the system event's
// probability are the narrowest bounds the information allows, for any system (series, parallel,
// k-out-of-n, cut sets, link sets). Solved with GLPK.
#include <cstdint>
#include <string>
#include <vector>

#include "mmrel/core/bounds/system_bounds.hpp"
#include "mmrel/core/bounds/system_structure.hpp"

namespace mmrel {

inline constexpr int kMaxLpComponents = 16;
/// The reports compute lp3 (third-order information, m(m-1)(m-2)/6 more rows) up to this m.
inline constexpr int kMaxLp3ReportComponents = 16;
/// From this m the LP with triples is solved by an interior point method over the whole cube instead of
/// the simplex: 1.7 s at m = 16, where the simplex took about two minutes (LpBoundsResult::interior_point).
inline constexpr int kMinInteriorPointComponents = 13;

/// P(E_i E_j E_k) for i < j < k, in lexicographic order of (i, j, k).
struct TripleProbabilities {
  std::vector<double> values;
  static std::size_t index(int m, int i, int j, int k);
};

struct LpBoundsResult {
  Interval bounds;
  int variables = 0, constraints = 0;
  bool used_triples = false;
  /// Whether GLPK's rational simplex confirmed both optima; false where it did not finish in its
  /// iteration limit (degenerate data): the floating-point optimum (tolerance 1e-10), widened to the
  /// certified bounds (interior_point).
  bool exact = true;
  /// Bounded by the interior point method: for lp3 from kMinInteriorPointComponents, and wherever the
  /// rational simplex did not confirm the floating optimum (exact false), whose interval then reaches
  /// out to the certified bounds (a floating optimum of degenerate data can lie inside the true one).
  /// Each certified bound is the dual objective at a dual point made feasible for every basic event,
  /// less its rounding error, so it lies outside the optimum (within 1e-8 of it where the tests have the
  /// rational simplex's).
  bool interior_point = false;
};

/// The structure's components are the m components of `p`. Throws InputError for m >
/// kMaxLpComponents, a structure over another number of components, or inconsistent information
/// (infeasible LP), and
/// std::runtime_error if GLPK fails.
LpBoundsResult lpBounds(const ComponentProbabilities& p, const SystemStructure& structure,
                        const TripleProbabilities* triples = nullptr);
/// The same LP with the marginals only (first-order information): the widest bounds of the system
/// that every method improves on; for a series system exactly Cornell's wide bounds (Eq. 11), for a
/// parallel system [max(0, sum P_i - (m - 1)), min P_i]. The reference of eta for general systems.
LpBoundsResult lpBoundsMarginalsOnly(const ComponentProbabilities& p, const SystemStructure& structure);

}  // namespace mmrel
