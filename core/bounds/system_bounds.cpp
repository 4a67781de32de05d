#include "mmrel/core/bounds/system_bounds.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Eigenvalues>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/normal/bivariate_normal.hpp"
#include "mmrel/core/normal/normal.hpp"

namespace mmrel {

namespace {

std::string entry(const std::string& name, Eigen::Index i, Eigen::Index j) {
  return name + "[" + std::to_string(i) + "][" + std::to_string(j) + "]";
}

std::vector<int> identityOrder(int m) {
  std::vector<int> order(static_cast<std::size_t>(m));
  std::iota(order.begin(), order.end(), 0);
  return order;
}

double clamp01(double v) {
  return std::clamp(v, 0.0, 1.0);
}

}  // namespace

void validateCorrelationMatrix(const Eigen::MatrixXd& rho, const std::string& name) {
  if (rho.rows() != rho.cols() || rho.rows() == 0) {
    throw InputError(name + ": expected a non-empty square matrix, got " + std::to_string(rho.rows()) +
                     " x " + std::to_string(rho.cols()));
  }
  for (Eigen::Index i = 0; i < rho.rows(); ++i) {
    for (Eigen::Index j = 0; j < rho.cols(); ++j) {
      const double v = rho(i, j);
      if (!std::isfinite(v) || v < -1.0 || v > 1.0) {
        throw InputError(entry(name, i, j) + ": a correlation must lie in [-1, 1], got " + formatValue(v));
      }
      if (i == j && v != 1.0)
        throw InputError(entry(name, i, j) + ": the diagonal must be 1, got " + formatValue(v));
      if (v != rho(j, i)) {
        throw InputError(entry(name, i, j) + ": the matrix must be symmetric, got " + formatValue(v) +
                         " and " + formatValue(rho(j, i)));
      }
    }
  }
  const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(rho).eigenvalues().minCoeff();
  if (smallest < -1e-10) {
    throw InputError(name +
                     ": not a valid correlation matrix: not positive semi-definite (smallest eigenvalue " +
                     formatValue(smallest) + ")");
  }
}

Eigen::MatrixXd commonCorrelation(int m, double rho) {
  Eigen::MatrixXd r = Eigen::MatrixXd::Constant(m, m, rho);
  r.diagonal().setOnes();
  return r;
}

void ComponentProbabilities::validate() const {
  const Eigen::Index m = pf.size();
  if (m == 0) throw InputError("system: no component");
  if (pf_pair.rows() != m || pf_pair.cols() != m) throw InputError("system: pf_pair must be m x m");
  for (Eigen::Index i = 0; i < m; ++i) {
    if (!std::isfinite(pf[i]) || pf[i] < 0.0 || pf[i] > 1.0) {
      throw InputError("pf[" + std::to_string(i) + "]: a probability must lie in [0, 1], got " +
                       formatValue(pf[i]));
    }
  }
}

ComponentProbabilities normalComponentProbabilities(const Eigen::VectorXd& beta, const Eigen::MatrixXd& rho) {
  const Eigen::Index m = beta.size();
  if (m == 0) throw InputError("beta: no component given");
  for (Eigen::Index i = 0; i < m; ++i) {
    if (!std::isfinite(beta[i])) {
      throw InputError("beta[" + std::to_string(i) + "]: must be finite, got " + formatValue(beta[i]));
    }
  }
  if (rho.rows() != m) {
    throw InputError("rho: expected a " + std::to_string(m) + " x " + std::to_string(m) + " matrix, got " +
                     std::to_string(rho.rows()) + " x " + std::to_string(rho.cols()));
  }
  validateCorrelationMatrix(rho);
  ComponentProbabilities p;
  p.pf.resize(m);
  p.pf_pair.resize(m, m);
  for (Eigen::Index i = 0; i < m; ++i) p.pf[i] = normalCdf(-beta[i]);  // Eq. 9
  for (Eigen::Index i = 0; i < m; ++i) {
    p.pf_pair(i, i) = p.pf[i];
    for (Eigen::Index j = 0; j < i; ++j) {
      p.pf_pair(i, j) = p.pf_pair(j, i) = bivariateNormalCdf(-beta[i], -beta[j], rho(i, j));  // Eq. 28
      if (rho(i, j) < 0.0) p.nonnegative_correlation = false;
    }
  }
  return p;
}

double ditlevsenLower(const ComponentProbabilities& p, const std::vector<int>& order) {
  // Eq. 17: P_1 + sum_{i>=2} max(P_i - sum_{j<i} P_ij, 0).
  double sum = p.pf[order[0]];
  for (std::size_t a = 1; a < order.size(); ++a) {
    double term = p.pf[order[a]];
    for (std::size_t b = 0; b < a; ++b) term -= p.pf_pair(order[a], order[b]);
    sum += std::max(term, 0.0);
  }
  return clamp01(sum);
}

double ditlevsenUpper(const ComponentProbabilities& p, const std::vector<int>& order) {
  // Eq. 18 with max over j < i: sum P_i - sum_{i>=2} max_{j<i} P_ij.
  double sum = p.pf.sum();
  for (std::size_t a = 1; a < order.size(); ++a) {
    double largest = 0.0;
    for (std::size_t b = 0; b < a; ++b) largest = std::max(largest, p.pf_pair(order[a], order[b]));
    sum -= largest;
  }
  return clamp01(sum);
}

DitlevsenOrdering ditlevsenBestOrder(const ComponentProbabilities& p) {
  p.validate();
  const int m = static_cast<int>(p.pf.size());
  DitlevsenOrdering best;
  std::vector<int> order = identityOrder(m);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return p.pf[a] > p.pf[b]; });
  best.lower_order = best.upper_order = order;
  best.bounds = {ditlevsenLower(p, order), ditlevsenUpper(p, order)};
  auto consider = [&](const std::vector<int>& o) {
    bool improved = false;
    const double lower = ditlevsenLower(p, o), upper = ditlevsenUpper(p, o);
    if (lower > best.bounds.lower) {
      best.bounds.lower = lower;
      best.lower_order = o;
      improved = true;
    }
    if (upper < best.bounds.upper) {
      best.bounds.upper = upper;
      best.upper_order = o;
      improved = true;
    }
    return improved;
  };
  if (m <= kExhaustiveOrderLimit) {
    std::vector<int> o = identityOrder(m);
    do {
      consider(o);
    } while (std::next_permutation(o.begin(), o.end()));
    return best;
  }
  best.exhaustive = false;
  // Each trial ordering costs m (m - 1) pair terms; the search stops at a fixed budget of them (a count,
  // not a time, so the result stays a function of the input). Without it the search grows as m^4 per
  // round (m = 400: 31 s); with it the search takes about a second at any m.
  const std::uint64_t trial_cost = static_cast<std::uint64_t>(m) * static_cast<std::uint64_t>(m - 1);
  std::uint64_t trials_left = std::max<std::uint64_t>(1, kBestOrderPairTermBudget / trial_cost);
  for (std::vector<int>* current : {&best.lower_order, &best.upper_order}) {
    for (int round = 0; round < m * m && !best.stopped_at_budget; ++round) {
      bool improved = false;
      for (int from = 0; from < m && !improved && !best.stopped_at_budget; ++from) {
        for (int to = 0; to < m && !improved; ++to) {
          if (from == to) continue;
          if (trials_left == 0) {
            best.stopped_at_budget = true;
            break;
          }
          --trials_left;
          std::vector<int> trial = *current;
          const int moved = trial[static_cast<std::size_t>(from)];
          trial.erase(trial.begin() + from);
          trial.insert(trial.begin() + to, moved);
          const double before_lower = best.bounds.lower, before_upper = best.bounds.upper;
          consider(trial);
          improved = current == &best.lower_order ? best.bounds.lower > before_lower * (1.0 + 1e-15)
                                                  : best.bounds.upper < before_upper * (1.0 - 1e-15);
        }
      }
      if (!improved) break;
    }
  }
  return best;
}

SeriesBounds seriesBounds(const ComponentProbabilities& p) {
  p.validate();
  const int m = static_cast<int>(p.pf.size());
  SeriesBounds s;
  s.wide.lower = p.pf.maxCoeff();  // Eq. 14
  if (p.nonnegative_correlation) {
    double survive = 1.0;
    for (int i = 0; i < m; ++i) survive *= 1.0 - p.pf[i];
    s.wide.upper = 1.0 - survive;  // Eq. 13, valid since P(E_i E_j) >= P_i P_j for rho >= 0
  } else {
    s.wide_uses_product = false;
    s.wide.upper = std::min(1.0, p.pf.sum());
    s.note =
        "some rho < 0: the product upper bound of Eq. 13 does not hold; wide upper bound is min(1, sum P_i)";
  }
  const std::vector<int> given = identityOrder(m);
  s.narrow = {ditlevsenLower(p, given), ditlevsenUpper(p, given)};
  s.decreasing_order = given;
  std::stable_sort(s.decreasing_order.begin(), s.decreasing_order.end(),
                   [&](int a, int b) { return p.pf[a] > p.pf[b]; });
  s.narrow_decreasing_pf = {ditlevsenLower(p, s.decreasing_order), ditlevsenUpper(p, s.decreasing_order)};
  const DitlevsenOrdering best = ditlevsenBestOrder(p);
  s.narrow_best_order = best.bounds;
  s.best_order = best.lower_order;
  s.best_order_exhaustive = best.exhaustive;
  s.best_order_stopped_at_budget = best.stopped_at_budget;
  return s;
}

ParallelBounds parallelBounds(const ComponentProbabilities& p) {
  p.validate();
  const Eigen::Index m = p.pf.size();
  ParallelBounds b;
  double lower;
  if (p.nonnegative_correlation) {
    lower = p.pf.prod();  // Eq. 26 lower bound, valid for rho >= 0
  } else {
    b.lower_uses_product = false;
    lower = std::max(0.0, p.pf.sum() - static_cast<double>(m - 1));
    b.note =
        "some rho < 0: the product lower bound of Eq. 26 does not hold; lower bound is max(0, sum P_i - (m - "
        "1))";
  }
  b.wide = {lower, p.pf.minCoeff()};
  double smallest_pair = p.pf.minCoeff();  // m = 1: the component itself
  for (Eigen::Index i = 0; i < m; ++i) {
    for (Eigen::Index j = 0; j < i; ++j) smallest_pair = std::min(smallest_pair, p.pf_pair(i, j));
  }
  b.narrow = {lower, smallest_pair};  // Eq. 27
  if (m == 2) {
    b.narrow_upper_is_exact = true;
    b.exact = p.pf_pair(0, 1);
  }
  return b;
}

double lengthReductionPercent(const Interval& reference, const Interval& other) {
  const double l = reference.length();
  if (!(l > 0.0)) return std::nan("");
  return (l - other.length()) / l * 100.0;
}

namespace {
double roundSignificant(double v, int digits) {
  if (v == 0.0 || !std::isfinite(v)) return v;
  const double magnitude = std::pow(10.0, digits - 1 - static_cast<int>(std::floor(std::log10(std::abs(v)))));
  return std::round(v * magnitude) / magnitude;
}
}  // namespace

double lengthReductionPercentRounded(const Interval& reference, const Interval& other) {
  const double l = roundSignificant(reference.length(), 3), o = roundSignificant(other.length(), 3);
  if (!(l > 0.0)) return std::nan("");
  return (l - o) / l * 100.0;
}

}  // namespace mmrel
