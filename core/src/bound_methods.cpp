#include "mmrel/core/bound_methods.hpp"

#include <algorithm>

#include "mmrel/core/improved_bounds.hpp"
#include "mmrel/core/trivariate_normal.hpp"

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

AllBounds allBounds(const ComponentProbabilities& p, const TripleProbabilities* triples) {
  AllBounds all;
  const SeriesBounds s = seriesBounds(p);
  const SeriesMethodBounds sm = seriesMethodBounds(p);
  all.series = {{"wide", s.wide, 0.0},
                {"narrow", s.narrow, 0.0},
                {"narrow_decreasing_pf", s.narrow_decreasing_pf, 0.0},
                {"narrow_best_order", s.narrow_best_order, 0.0},
                {"kounias", sm.kounias, 0.0},
                {"hunter", sm.hunter, 0.0}};
  const ParallelBounds b = parallelBounds(p);
  const ParallelMethodBounds pm = parallelMethodBounds(p);
  all.parallel = {{"wide", b.wide, 0.0},
                  {"narrow", b.narrow, 0.0},
                  {"narrow_best_order", pm.narrow_best_order, 0.0},
                  {"kounias", pm.kounias, 0.0},
                  {"hunter", pm.hunter, 0.0}};
  const int m = static_cast<int>(p.pf.size());
  if (m <= kMaxLpComponents) {
    all.series.push_back({"lp", lpBounds(p, seriesFailure()).bounds, 0.0});
    all.parallel.push_back({"lp", lpBounds(p, parallelFailure(m)).bounds, 0.0});
    if (triples != nullptr) {
      all.series.push_back({"lp3", lpBounds(p, seriesFailure(), triples).bounds, 0.0});
      all.parallel.push_back({"lp3", lpBounds(p, parallelFailure(m), triples).bounds, 0.0});
    }
  }
  finish(all.series);
  finish(all.parallel);
  return all;
}

const char* toString(BoundsMethods methods) {
  return methods == BoundsMethods::kAll ? "all" : "classic";
}

std::optional<BoundsMethods> parseBoundsMethods(std::string_view name) {
  for (BoundsMethods m : {BoundsMethods::kClassic, BoundsMethods::kAll}) {
    if (name == toString(m)) return m;
  }
  return std::nullopt;
}

BoundsReport computeBounds(const Eigen::VectorXd& beta, const Eigen::MatrixXd& rho, BoundsMethods methods) {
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
