#include "mmrel/core/bounds/detail/boolean_lp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include <Eigen/Dense>

namespace mmrel::detail {

namespace {

using Vec = std::vector<double>;

constexpr int kMaxIterations = 200;  // converged runs take 15 to 90 (m = 6 to 16)

// v[x] <- sum of v over the events containing x (each bit in turn: m 2^m additions).
template <class T>
void supersetSums(int m, std::vector<T>& v) {
  for (int i = 0; i < m; ++i) {
    const std::uint32_t bit = 1u << i;
    for (std::uint32_t x = 0; x < v.size(); ++x)
      if ((x & bit) == 0) v[x] += v[x | bit];
  }
}

// v[x] <- sum of v over the events contained in x.
template <class T>
void subsetSums(int m, std::vector<T>& v) {
  for (int i = 0; i < m; ++i) {
    const std::uint32_t bit = 1u << i;
    for (std::uint32_t x = 0; x < v.size(); ++x)
      if ((x & bit) != 0) v[x] += v[x ^ bit];
  }
}

// The constraint matrix A (a row per event set S, a column per basic event x, A_Sx = [x ⊇ S]) and its
// normal equations, by the transforms.
class CubeOperators {
 public:
  explicit CubeOperators(const BooleanLp& lp) : lp_(lp), work_(std::size_t{1} << lp.m) {}

  Eigen::VectorXd apply(const Vec& v) {  // A v
    work_ = v;
    supersetSums(lp_.m, work_);
    Eigen::VectorXd r(static_cast<Eigen::Index>(lp_.rows.size()));
    for (std::size_t k = 0; k < lp_.rows.size(); ++k) r[static_cast<Eigen::Index>(k)] = work_[lp_.rows[k]];
    return r;
  }

  void applyTransposed(const Eigen::VectorXd& y, Vec& out) const {  // A' y
    out.assign(std::size_t{1} << lp_.m, 0.0);
    for (std::size_t k = 0; k < lp_.rows.size(); ++k) out[lp_.rows[k]] += y[static_cast<Eigen::Index>(k)];
    subsetSums(lp_.m, out);
  }

  // A diag(d) A': entry (S, T) is the sum of d over the events containing S ∪ T.
  Eigen::MatrixXd normalMatrix(const Vec& d) {
    work_ = d;
    supersetSums(lp_.m, work_);
    const auto r = static_cast<Eigen::Index>(lp_.rows.size());
    Eigen::MatrixXd M(r, r);
    for (Eigen::Index i = 0; i < r; ++i)
      for (Eigen::Index j = 0; j <= i; ++j)
        M(i, j) = M(j, i) =
            work_[lp_.rows[static_cast<std::size_t>(i)] | lp_.rows[static_cast<std::size_t>(j)]];
    return M;
  }

 private:
  const BooleanLp& lp_;
  Vec work_;
};

// The normal equations, equilibrated (unit diagonal) before the Cholesky factorization: the rows'
// probabilities span many orders of magnitude, and an absolute regularization would swamp the small ones.
class NormalSolver {
 public:
  bool factor(Eigen::MatrixXd M) {
    scale_ = M.diagonal().cwiseMax(std::numeric_limits<double>::min()).cwiseSqrt().cwiseInverse();
    equilibrated_ = scale_.asDiagonal() * M * scale_.asDiagonal();
    M = equilibrated_;
    M.diagonal().array() += 1e-13;
    llt_.compute(M);
    return llt_.info() == Eigen::Success;
  }
  // With two steps of iterative refinement against the unregularized matrix.
  Eigen::VectorXd solve(const Eigen::VectorXd& rhs) const {
    const Eigen::VectorXd r = scale_.asDiagonal() * rhs;
    Eigen::VectorXd z = llt_.solve(r);
    for (int k = 0; k < 2; ++k) z += llt_.solve(r - equilibrated_ * z);
    return scale_.asDiagonal() * z;
  }

 private:
  Eigen::VectorXd scale_;
  Eigen::MatrixXd equilibrated_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
};

struct Iterate {
  Vec p, s;  // primal basic-event probabilities, dual slacks
  Eigen::VectorXd y;
};

// Mehrotra's starting point: the least-norm p with A p = b and the least-squares (y, s), shifted
// positive.
Iterate mehrotraStart(CubeOperators& ops, const BooleanLp& lp, const Vec& cost) {
  const std::size_t n = cost.size();
  NormalSolver solver;
  solver.factor(ops.normalMatrix(Vec(n, 1.0)));
  Iterate it;
  ops.applyTransposed(
      solver.solve(Eigen::Map<const Eigen::VectorXd>(lp.b.data(), static_cast<Eigen::Index>(lp.b.size()))),
      it.p);
  it.y = solver.solve(ops.apply(cost));
  Vec aty;
  ops.applyTransposed(it.y, aty);
  it.s.resize(n);
  for (std::size_t x = 0; x < n; ++x) it.s[x] = cost[x] - aty[x];
  const double dp = std::max(-1.5 * *std::min_element(it.p.begin(), it.p.end()), 0.0);
  const double ds = std::max(-1.5 * *std::min_element(it.s.begin(), it.s.end()), 0.0);
  double ps = 0.0, sum_p = 0.0, sum_s = 0.0;
  for (std::size_t x = 0; x < n; ++x) {
    ps += (it.p[x] + dp) * (it.s[x] + ds);
    sum_p += it.p[x] + dp;
    sum_s += it.s[x] + ds;
  }
  for (std::size_t x = 0; x < n; ++x) {
    it.p[x] += dp + 0.5 * ps / sum_s;
    it.s[x] += ds + 0.5 * ps / sum_p;
  }
  return it;
}

// The largest steps in (0, 1] that keep p + a dp and s + a ds nonnegative.
std::pair<double, double> stepLengths(const Iterate& it, const Vec& dp, const Vec& ds) {
  double ap = 1.0, ad = 1.0;
  for (std::size_t x = 0; x < dp.size(); ++x) {
    if (dp[x] < 0.0) ap = std::min(ap, -it.p[x] / dp[x]);
    if (ds[x] < 0.0) ad = std::min(ad, -it.s[x] / ds[x]);
  }
  return {ap, ad};
}

// The dual bound of the minimum at y: b'y shifted by the largest violation of A'y <= cost over every
// basic event, in long double, less a bound on its rounding error.
double certifiedMinimum(const BooleanLp& lp, const Vec& cost, const Eigen::VectorXd& y) {
  std::vector<long double> aty(cost.size(), 0.0L);
  long double by = 0.0L, norm = 0.0L, weighted = 0.0L;
  for (std::size_t k = 0; k < lp.rows.size(); ++k) {
    const long double yk = y[static_cast<Eigen::Index>(k)];
    aty[lp.rows[k]] += yk;
    by += yk * static_cast<long double>(lp.b[k]);
    norm += std::fabs(yk);
    weighted += std::fabs(yk) * static_cast<long double>(lp.b[k]);
  }
  subsetSums(lp.m, aty);
  long double violation = 0.0L;
  for (std::size_t x = 0; x < cost.size(); ++x) violation = std::max(violation, aty[x] - cost[x]);
  // Each (A'y)_x is a sum of at most m + 1 roundings of partial sums bounded by |y|_1, b'y one of
  // rows roundings of terms |y_S| b_S (with a factor 2 for the products and the final conversion).
  const long double u = std::numeric_limits<long double>::epsilon();
  const long double rounding =
      2.0L * u *
          (static_cast<long double>(lp.m + 1) * norm + static_cast<long double>(lp.rows.size()) * weighted) +
      std::numeric_limits<double>::epsilon() * std::fabs(by);
  return static_cast<double>(by - violation - rounding);
}

}  // namespace

BooleanLp booleanLpOf(const ComponentProbabilities& p, const SystemStructure& structure,
                      const TripleProbabilities* triples) {
  const int m = static_cast<int>(p.pf.size());
  BooleanLp lp;
  lp.m = m;
  lp.rows.push_back(0);
  lp.b.push_back(1.0);
  for (int i = 0; i < m; ++i) {
    lp.rows.push_back(1u << i);
    lp.b.push_back(p.pf[i]);
  }
  for (int i = 0; i < m; ++i)
    for (int j = i + 1; j < m; ++j) {
      lp.rows.push_back((1u << i) | (1u << j));
      lp.b.push_back(p.pf_pair(i, j));
    }
  for (int i = 0; triples != nullptr && i < m; ++i)
    for (int j = i + 1; j < m; ++j)
      for (int k = j + 1; k < m; ++k) {
        lp.rows.push_back((1u << i) | (1u << j) | (1u << k));
        lp.b.push_back(triples->values.at(TripleProbabilities::index(m, i, j, k)));
      }
  lp.cost.resize(std::size_t{1} << m);
  for (std::uint32_t x = 0; x < lp.cost.size(); ++x) lp.cost[x] = structure.failsWhen(x) ? 1.0 : 0.0;
  return lp;
}

// Mehrotra's predictor-corrector method on min c'p, A p = b, p >= 0; the dual is max b'y, A'y + s = c.
BooleanLpBound booleanLpBound(const BooleanLp& lp, bool maximize) {
  const std::size_t n = std::size_t{1} << lp.m;
  Vec cost = lp.cost;
  if (maximize)
    for (double& c : cost) c = -c;
  CubeOperators ops(lp);
  Iterate it = mehrotraStart(ops, lp, cost);
  const Eigen::Map<const Eigen::VectorXd> b(lp.b.data(), static_cast<Eigen::Index>(lp.b.size()));
  Vec aty, rd(n), d(n), rc(n), dp(n), ds(n), v(n), atdy;
  NormalSolver solver;
  BooleanLpBound result;
  // The scale of "negligible": the optimum may be 0 (a parallel system's lower bound), so relative to
  // the smallest row probability as well.
  const double smallest = *std::min_element(lp.b.begin(), lp.b.end());
  const double floor = 1e-6 * std::max(smallest, std::numeric_limits<double>::min());
  double last_dual = std::numeric_limits<double>::infinity();
  int stable = 0;
  for (; result.iterations < kMaxIterations; ++result.iterations) {
    const Eigen::VectorXd rp = b - ops.apply(it.p);
    result.primal_residual = 0.0;
    for (Eigen::Index k = 0; k < rp.size(); ++k)
      result.primal_residual = std::max(result.primal_residual, std::abs(rp[k]) / std::max(b[k], floor));
    ops.applyTransposed(it.y, aty);
    double rd_max = 0.0, mu = 0.0;
    for (std::size_t x = 0; x < n; ++x) {
      rd[x] = cost[x] - aty[x] - it.s[x];
      rd_max = std::max(rd_max, std::abs(rd[x]));
      mu += it.p[x] * it.s[x];
      d[x] = it.p[x] / it.s[x];
    }
    const double dual = b.dot(it.y);
    if (!std::isfinite(dual) || !std::isfinite(mu)) break;  // diverging: inconsistent rows
    // Converged: nearly primal feasible (the data are consistent), dual feasible, the complementarity
    // gap negligible and the dual objective settled.
    const double size = std::max(std::abs(dual), floor);
    const bool settled = result.primal_residual <= 1e-6 && rd_max <= 1e-12 && mu <= 1e-12 * size &&
                         std::abs(dual - last_dual) <= 1e-14 * size;
    stable = settled ? stable + 1 : 0;
    last_dual = dual;
    if (stable >= 2) {
      result.converged = true;
      break;
    }
    if (!solver.factor(ops.normalMatrix(d))) break;
    // A direction for the complementarity target rc: M dy = rp - A S^-1 rc + A D rd.
    auto direction = [&] {
      for (std::size_t x = 0; x < n; ++x) v[x] = -rc[x] / it.s[x] + d[x] * rd[x];
      const Eigen::VectorXd dy = solver.solve(rp + ops.apply(v));
      ops.applyTransposed(dy, atdy);
      for (std::size_t x = 0; x < n; ++x) {
        ds[x] = rd[x] - atdy[x];
        dp[x] = (rc[x] - it.p[x] * ds[x]) / it.s[x];
      }
      return dy;
    };
    for (std::size_t x = 0; x < n; ++x) rc[x] = -it.p[x] * it.s[x];
    direction();  // the affine predictor
    auto [ap, ad] = stepLengths(it, dp, ds);
    double mu_affine = 0.0;
    for (std::size_t x = 0; x < n; ++x) mu_affine += (it.p[x] + ap * dp[x]) * (it.s[x] + ad * ds[x]);
    const double sigma = std::pow(mu_affine / mu, 3);
    for (std::size_t x = 0; x < n; ++x)
      rc[x] = sigma * mu / static_cast<double>(n) - it.p[x] * it.s[x] - dp[x] * ds[x];
    const Eigen::VectorXd dy = direction();  // the corrector
    std::tie(ap, ad) = stepLengths(it, dp, ds);
    ap = std::min(1.0, 0.995 * ap);
    ad = std::min(1.0, 0.995 * ad);
    for (std::size_t x = 0; x < n; ++x) {
      it.p[x] += ap * dp[x];
      it.s[x] += ad * ds[x];
    }
    it.y += ad * dy;
  }
  const double minimum = certifiedMinimum(lp, cost, it.y);
  result.value = maximize ? -minimum : minimum;
  return result;
}

}  // namespace mmrel::detail
