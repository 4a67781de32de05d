#include "mmrel/core/bounds/bound_methods.hpp"

#include <algorithm>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/bounds/improved_bounds.hpp"
#include "mmrel/core/normal/trivariate_normal.hpp"

namespace mmrel {

namespace {

void finish(std::vector<NamedInterval>& list) {
  const Interval wide = list.front().interval;
  for (NamedInterval& n : list) n.eta = lengthReductionPercent(wide, n.interval);
}

// The narrowest interval; among equally narrow ones the last listed (the LP, which is the narrowest
// possible for its information, comes last).
const NamedInterval& tightest(const std::vector<NamedInterval>& list) {
  const NamedInterval* best = &list.front();
  for (const NamedInterval& n : list) {
    if (n.interval.length() <= best->interval.length() * (1.0 + 1e-12) + 1e-300) best = &n;
  }
  return *best;
}

}  // namespace

const NamedInterval& AllBounds::tightestSeries() const {
  return tightest(series);
}
const NamedInterval& AllBounds::tightestParallel() const {
  return tightest(parallel);
}

TripleProbabilities normalTripleProbabilities(const Eigen::VectorXd& beta, const Eigen::MatrixXd& rho) {
  const Eigen::Index m = beta.size();
  TripleProbabilities t;
  for (Eigen::Index i = 0; i < m; ++i) {
    for (Eigen::Index j = i + 1; j < m; ++j) {
      for (Eigen::Index k = j + 1; k < m; ++k) {
        t.values.push_back(
            trivariateNormalCdf(-beta[i], -beta[j], -beta[k], rho(i, j), rho(i, k), rho(j, k)));
      }
    }
  }
  return t;
}

namespace {

// lp and, with triples, lp3 of a structure over the components of `p` (m <= kMaxLpComponents only).
void appendLp(std::vector<NamedInterval>& list, const ComponentProbabilities& p,
              const SystemStructure& structure, const TripleProbabilities* triples) {
  if (p.pf.size() > kMaxLpComponents) return;
  list.push_back({BoundMethod::kLp, lpBounds(p, structure).bounds});
  if (triples != nullptr) list.push_back({BoundMethod::kLp3, lpBounds(p, structure, triples).bounds});
}

}  // namespace

std::vector<NamedInterval> seriesSystemBounds(const ComponentProbabilities& p,
                                              const TripleProbabilities* triples) {
  using M = BoundMethod;
  const int m = static_cast<int>(p.pf.size());
  const SeriesBounds s = seriesBounds(p);
  const SeriesMethodBounds sm = seriesMethodBounds(p);
  std::vector<NamedInterval> list = {{M::kWide, s.wide},
                                     {M::kNarrow, s.narrow},
                                     {M::kNarrowDecreasingPf, s.narrow_decreasing_pf},
                                     {M::kNarrowBestOrder, s.narrow_best_order},
                                     {M::kKounias, sm.kounias},
                                     {M::kHunter, sm.hunter}};
  appendLp(list, p, SystemStructure::series(m), triples);
  finish(list);
  return list;
}

std::vector<NamedInterval> parallelSystemBounds(const ComponentProbabilities& p,
                                                const TripleProbabilities* triples) {
  using M = BoundMethod;
  const int m = static_cast<int>(p.pf.size());
  const ParallelBounds b = parallelBounds(p);
  const ParallelMethodBounds pm = parallelMethodBounds(p);
  std::vector<NamedInterval> list = {{M::kWide, b.wide},
                                     {M::kNarrow, b.narrow},
                                     {M::kNarrowBestOrder, pm.narrow_best_order},
                                     {M::kKounias, pm.kounias},
                                     {M::kHunter, pm.hunter}};
  appendLp(list, p, SystemStructure::parallel(m), triples);
  finish(list);
  return list;
}

std::vector<NamedInterval> figureBounds(const ComponentProbabilities& p, const SystemStructure& structure,
                                        const TripleProbabilities* triples) {
  // One component is both a series and a parallel system; its series list is taken.
  if (structure.isSeries()) return seriesSystemBounds(p, triples);
  if (structure.isParallel()) return parallelSystemBounds(p, triples);
  return lpFigureBounds(p, structure, triples);
}

std::vector<NamedInterval> lpFigureBounds(const ComponentProbabilities& p, const SystemStructure& structure,
                                          const TripleProbabilities* triples) {
  std::vector<NamedInterval> list = {{BoundMethod::kFirstOrder, lpBoundsMarginalsOnly(p, structure).bounds},
                                     {BoundMethod::kLp, lpBounds(p, structure).bounds}};
  if (triples != nullptr) list.push_back({BoundMethod::kLp3, lpBounds(p, structure, triples).bounds});
  finish(list);
  return list;
}

AllBounds allBounds(const ComponentProbabilities& p, const TripleProbabilities* triples) {
  return {seriesSystemBounds(p, triples), parallelSystemBounds(p, triples)};
}

BoundsReport computeBounds(const Eigen::VectorXd& beta, const Eigen::MatrixXd& rho, BoundsMethods methods) {
  if (beta.size() > kMaxBoundsComponents) {
    throw InputError(
        "beta: " + std::to_string(beta.size()) + " components; the bounds need every pair's " +
        "bivariate normal and an eigen-decomposition of the m x m correlation matrix (m = 2000: " +
        "about 14 s), the limit is " + std::to_string(kMaxBoundsComponents));
  }
  BoundsReport r;
  r.methods = methods;
  r.probabilities = normalComponentProbabilities(beta, rho);
  r.series = seriesBounds(r.probabilities);
  r.parallel = parallelBounds(r.probabilities);
  if (methods == BoundsMethods::kAll) {
    const Eigen::Index m = beta.size();
    std::optional<TripleProbabilities> triples;
    if (m >= 3 && m <= kMaxLp3ReportComponents) triples = normalTripleProbabilities(beta, rho);
    r.every_method = allBounds(r.probabilities, triples ? &*triples : nullptr);
  }
  return r;
}

}  // namespace mmrel
