#pragma once
// Narrower bounds from the same marginal and pairwise information (Section 3 of the paper uses only
// Cornell's and Ditlevsen's): Kounias' and Hunter's upper bounds, and Ditlevsen's (best ordering),
// Kounias' and Hunter's bounds for intersections by De Morgan. Ditlevsen's best ordering for the
// series system is in system_bounds.hpp.
#include <vector>

#include "mmrel/core/bounds/system_bounds.hpp"

namespace mmrel {

/// Kounias (1968): P(union) <= sum P_i - max_j sum_{i != j} P_ij.
double kouniasUpper(const ComponentProbabilities& p);

/// Hunter (1976): P(union) <= sum P_i - sum over the edges of a maximum-weight spanning tree of the
/// P_ij (Kruskal); the best bound of the family of spanning-tree bounds.
double hunterUpper(const ComponentProbabilities& p);

/// The probabilities of the complements: P(not E_i) = 1 - P_i, P(not E_i, not E_j) = 1 - P_i - P_j + P_ij.
/// Used to bound an intersection as 1 - P(union of complements). Absolute accuracy about 1e-16, so
/// these intersection bounds are informative only above that.
ComponentProbabilities complementProbabilities(const ComponentProbabilities& p);

/// Series bounds by method, [lower, upper].
struct SeriesMethodBounds {
  Interval kounias;  ///< [best Ditlevsen lower, Kounias]
  Interval hunter;   ///< [best Ditlevsen lower, Hunter]
};
SeriesMethodBounds seriesMethodBounds(const ComponentProbabilities& p);

/// Parallel (intersection) bounds by the same methods applied to the complements, each clipped to
/// Eq. 27's [product or Frechet lower, min P_ij].
struct ParallelMethodBounds {
  Interval narrow_best_order, kounias, hunter;
};
ParallelMethodBounds parallelMethodBounds(const ComponentProbabilities& p);

}  // namespace mmrel
