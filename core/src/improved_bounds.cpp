#include "mmrel/core/improved_bounds.hpp"

#include <algorithm>
#include <numeric>

#include "mmrel/core/error.hpp"

namespace mmrel {

namespace {

constexpr int kExhaustiveLimit = 8;

std::vector<int> decreasingOrder(const ComponentProbabilities& p) {
  std::vector<int> order(static_cast<std::size_t>(p.pf.size()));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return p.pf[a] > p.pf[b]; });
  return order;
}

}  // namespace

OrderedBound ditlevsenLowerBestOrder(const ComponentProbabilities& p) {
  p.validate();
  const int m = static_cast<int>(p.pf.size());
  OrderedBound best;
  best.order = decreasingOrder(p);
  best.value = ditlevsenLower(p, best.order);
  if (m <= kExhaustiveLimit) {
    std::vector<int> order(static_cast<std::size_t>(m));
    std::iota(order.begin(), order.end(), 0);
    do {
      const double v = ditlevsenLower(p, order);
      if (v > best.value) {
        best.value = v;
        best.order = order;
      }
    } while (std::next_permutation(order.begin(), order.end()));
    return best;
  }
  // Heuristic: from the decreasing order, move one component to another position whenever that
  // raises the bound; stop when no single move does (or after m^2 rounds).
  best.exhaustive = false;
  for (int round = 0; round < m * m; ++round) {
    bool improved = false;
    for (int from = 0; from < m && !improved; ++from) {
      for (int to = 0; to < m && !improved; ++to) {
        if (from == to) continue;
        std::vector<int> trial = best.order;
        const int moved = trial[static_cast<std::size_t>(from)];
        trial.erase(trial.begin() + from);
        trial.insert(trial.begin() + to, moved);
        const double v = ditlevsenLower(p, trial);
        if (v > best.value * (1.0 + 1e-15)) {
          best.value = v;
          best.order = trial;
          improved = true;
        }
      }
    }
    if (!improved) break;
  }
  return best;
}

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
  s.best = ditlevsenLowerBestOrder(p);
  s.narrow_best_order = {s.best.value, ditlevsenUpper(p, s.best.order)};
  const double lower = p.pf.maxCoeff();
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
  const OrderedBound best = ditlevsenLowerBestOrder(c);
  ParallelMethodBounds b;
  b.narrow_best_order = clip(1.0 - ditlevsenUpper(c, best.order), 1.0 - best.value);
  b.kounias = clip(1.0 - kouniasUpper(c), 1.0 - c.pf.maxCoeff());
  b.hunter = clip(1.0 - hunterUpper(c), 1.0 - c.pf.maxCoeff());
  return b;
}

}  // namespace mmrel
