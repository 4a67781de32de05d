#include "mmrel/core/bounds/improved_bounds.hpp"

#include <algorithm>
#include <numeric>

#include "mmrel/core/base/error.hpp"

namespace mmrel {

double kouniasUpper(const ComponentProbabilities& p) {
  p.validate();
  const Eigen::Index m = p.pf.size();
  double largest = 0.0;
  for (Eigen::Index j = 0; j < m; ++j) {
    double sum = 0.0;
    for (Eigen::Index i = 0; i < m; ++i) {
      if (i != j) sum += p.pf_pair(i, j);
    }
    largest = std::max(largest, sum);
  }
  return std::clamp(p.pf.sum() - largest, 0.0, 1.0);
}

double hunterUpper(const ComponentProbabilities& p) {
  p.validate();
  const int m = static_cast<int>(p.pf.size());
  // Kruskal on the edges sorted by decreasing P_ij, with a union-find forest.
  std::vector<std::pair<int, int>> edges;
  for (int i = 0; i < m; ++i) {
    for (int j = i + 1; j < m; ++j) edges.emplace_back(i, j);
  }
  std::stable_sort(edges.begin(), edges.end(), [&](const auto& a, const auto& b) {
    return p.pf_pair(a.first, a.second) > p.pf_pair(b.first, b.second);
  });
  std::vector<int> parent(static_cast<std::size_t>(m));
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x)
      x = parent[static_cast<std::size_t>(x)] =
          parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    return x;
  };
  double tree = 0.0;
  for (const auto& [a, b] : edges) {
    const int ra = root(a), rb = root(b);
    if (ra == rb) continue;
    parent[static_cast<std::size_t>(ra)] = rb;
    tree += p.pf_pair(a, b);
  }
  return std::clamp(p.pf.sum() - tree, 0.0, 1.0);
}

ComponentProbabilities complementProbabilities(const ComponentProbabilities& p) {
  p.validate();
  const Eigen::Index m = p.pf.size();
  ComponentProbabilities c;
  c.pf = (1.0 - p.pf.array()).matrix();
  c.pf_pair.resize(m, m);
  for (Eigen::Index i = 0; i < m; ++i) {
    for (Eigen::Index j = 0; j < m; ++j) {
      c.pf_pair(i, j) = i == j ? c.pf[i] : std::clamp(1.0 - p.pf[i] - p.pf[j] + p.pf_pair(i, j), 0.0, 1.0);
    }
  }
  c.nonnegative_correlation = p.nonnegative_correlation;  // corr(not A, not B) = corr(A, B)
  return c;
}

SeriesMethodBounds seriesMethodBounds(const ComponentProbabilities& p) {
  SeriesMethodBounds s;
  // Kounias and Hunter bound the union from above; the best lower bound of the same information
  // (Ditlevsen over orderings) completes each interval.
  const double lower = ditlevsenBestOrder(p).bounds.lower;
  s.kounias = {lower, std::max(lower, kouniasUpper(p))};
  s.hunter = {lower, std::max(lower, hunterUpper(p))};
  return s;
}

ParallelMethodBounds parallelMethodBounds(const ComponentProbabilities& p) {
  const ParallelBounds eq27 = parallelBounds(p);
  const ComponentProbabilities c = complementProbabilities(p);
  // P(all fail) = 1 - P(some survives); a union interval [l, u] of the complements gives [1 - u, 1 - l].
  auto clip = [&](double lower, double upper) {
    Interval i{std::max(eq27.narrow.lower, lower), std::min(eq27.narrow.upper, upper)};
    if (i.lower > i.upper) i.lower = i.upper;  // round-off of the complements
    return i;
  };
  const DitlevsenOrdering best = ditlevsenBestOrder(c);
  ParallelMethodBounds b;
  b.narrow_best_order = clip(1.0 - best.bounds.upper, 1.0 - best.bounds.lower);
  b.kounias = clip(1.0 - kouniasUpper(c), 1.0 - best.bounds.lower);
  b.hunter = clip(1.0 - hunterUpper(c), 1.0 - best.bounds.lower);
  return b;
}

}  // namespace mmrel
