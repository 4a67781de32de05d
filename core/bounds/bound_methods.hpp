#pragma once
// The bounds vocabulary: the bounds of a figure from its components' marginal, pairwise (and triple)
// probabilities and its structure, by every method that applies, as named intervals with eta (Eq. 32:
// the reduction of the interval length against the widest interval of the same information).
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mmrel/core/base/names.hpp"
#include "mmrel/core/bounds/lp_bounds.hpp"
#include "mmrel/core/bounds/system_bounds.hpp"

namespace mmrel {

/// Every bounding method. The paper's wide and narrow bounds and their refinements apply to series
/// and parallel structures; first_order (the LP with the marginals only), lp and lp3 to any.
enum class BoundMethod {
  kWide,                ///< Eq. 15 (series), Eq. 26 (parallel)
  kNarrow,              ///< Eq. 17-18 in the given order (series), Eq. 27 (parallel)
  kNarrowDecreasingPf,  ///< Ditlevsen in the order of decreasing Pf (series)
  kNarrowBestOrder,     ///< Ditlevsen over orderings
  kKounias,
  kHunter,
  kFirstOrder,  ///< LP with the marginals only: eta's reference for general structures
  kLp,          ///< LP with the pairs
  kLp3,         ///< LP with the pairs and triples
};
constexpr std::array<Named<BoundMethod>, 9> nameTable(BoundMethod) {
  return {{{BoundMethod::kWide, "wide"},
           {BoundMethod::kNarrow, "narrow"},
           {BoundMethod::kNarrowDecreasingPf, "narrow_decreasing_pf"},
           {BoundMethod::kNarrowBestOrder, "narrow_best_order"},
           {BoundMethod::kKounias, "kounias"},
           {BoundMethod::kHunter, "hunter"},
           {BoundMethod::kFirstOrder, "first_order"},
           {BoundMethod::kLp, "lp"},
           {BoundMethod::kLp3, "lp3"}}};
}
/// "wide", "narrow", "narrow_decreasing_pf", "narrow_best_order", "kounias", "hunter", "first_order",

struct NamedInterval {
  BoundMethod method = BoundMethod::kWide;
  Interval interval;
  double eta = 0.0;  ///< Eq. 32 against the first (widest) interval of the list, %
  const char* name() const { return toString(method); }
};

struct AllBounds {
  std::vector<NamedInterval> series, parallel;
  /// The narrowest interval of each system and its method.
  const NamedInterval& tightestSeries() const;
  const NamedInterval& tightestParallel() const;
};

/// P(E_i E_j E_k) = Phi3(-beta_i, -beta_j, -beta_k; rho) for i < j < k (the third-order information of lp3).
TripleProbabilities normalTripleProbabilities(const Eigen::VectorXd& beta, const Eigen::MatrixXd& rho);

/// The bounds of a structure over the components of `p` by every method that applies, the widest
/// first: for a series or a parallel structure the paper's methods and their refinements, then lp
/// (m <= 16) and lp3 when triples are given; for any other structure lpFigureBounds. One LP solve per
/// method.
std::vector<NamedInterval> figureBounds(const ComponentProbabilities& p, const SystemStructure& structure,
                                        const TripleProbabilities* triples = nullptr);
/// The series (parallel) system of the components of `p` by the paper's methods and their refinements,
/// then lp (m <= 16) and lp3 when triples are given.
std::vector<NamedInterval> seriesSystemBounds(const ComponentProbabilities& p,
                                              const TripleProbabilities* triples = nullptr);
std::vector<NamedInterval> parallelSystemBounds(const ComponentProbabilities& p,
                                                const TripleProbabilities* triples = nullptr);
/// The LP family for any structure (m <= 16): first_order (the marginals only, eta's reference), lp,
/// and lp3 when triples are given.
std::vector<NamedInterval> lpFigureBounds(const ComponentProbabilities& p, const SystemStructure& structure,
                                          const TripleProbabilities* triples = nullptr);

/// figureBounds of the series and of the parallel structure of the components of `p`.
AllBounds allBounds(const ComponentProbabilities& p, const TripleProbabilities* triples = nullptr);

/// Which methods `computeBounds` runs: the paper's wide and narrow bounds (with Ditlevsen over
/// orderings), or every method (Kounias, Hunter, LP; lp3 for 3 to kMaxLp3ReportComponents components).
enum class BoundsMethods { kClassic, kAll };
constexpr std::array<Named<BoundsMethods>, 2> nameTable(BoundsMethods) {
  return {{{BoundsMethods::kClassic, "classic"}, {BoundsMethods::kAll, "all"}}};
}

/// The bounds of the series and the parallel system of components with these reliability indices
/// and correlations, by the normal model (Pf_i = Phi(-beta_i), P_ij by Eq. 28).
struct BoundsReport {
  BoundsMethods methods = BoundsMethods::kClassic;
  ComponentProbabilities probabilities;
  SeriesBounds series;
  ParallelBounds parallel;
  std::optional<AllBounds> every_method;  ///< with kAll
};

/// The most components computeBounds takes: its work grows as m^2 (pairs) and m^3 (the correlation
/// matrix check).
inline constexpr Eigen::Index kMaxBoundsComponents = 2000;

/// Throws InputError for a bad index or correlation matrix (naming it), or more than
/// kMaxBoundsComponents components.
BoundsReport computeBounds(const Eigen::VectorXd& beta, const Eigen::MatrixXd& rho, BoundsMethods methods);

}  // namespace mmrel
