// Ditlevsen's best order, Kounias, Hunter and the LP bounds (beside the others; the LP itself is in
// test_lp_bounds.cpp): validity against exact or sampled
// probabilities of the Gaussian model, and the ordering of their widths.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include <Eigen/Cholesky>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/bounds/bound_methods.hpp"
#include "mmrel/core/bounds/detail/boolean_lp.hpp"
#include "mmrel/core/bounds/improved_bounds.hpp"
#include "mmrel/core/bounds/lp_bounds.hpp"
#include "mmrel/core/normal/normal.hpp"

namespace mmrel {
namespace {

constexpr double kTol = 1e-12;

ComponentProbabilities paperSeries() {
  Eigen::VectorXd beta(3);
  beta << 3.0564, 3.1241, 3.0124;
  return normalComponentProbabilities(beta, commonCorrelation(3, 0.8));
}

// A random valid correlation matrix with entries in about [-0.9, 0.95]: normalized random loadings.
Eigen::MatrixXd randomCorrelation(std::mt19937_64& rng, int m) {
  std::normal_distribution<double> z;
  Eigen::MatrixXd loadings(m, 3);
  for (int i = 0; i < m; ++i) {
    for (int k = 0; k < 3; ++k) loadings(i, k) = z(rng) + (k == 0 ? 1.0 : 0.0);
    loadings.row(i).normalize();
  }
  Eigen::MatrixXd r = 0.95 * loadings * loadings.transpose();
  r.diagonal().setOnes();
  return r;
}

struct Sampled {
  double series = 0, parallel = 0, n = 0;
};

// P(union) and P(intersection) of {Z_i <= -beta_i} for Z ~ N(0, rho), by a fixed-seed sample.
Sampled sampleGaussian(const Eigen::VectorXd& beta, const Eigen::MatrixXd& rho, int n, std::uint64_t seed) {
  const Eigen::MatrixXd l = rho.llt().matrixL();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> z;
  const int m = static_cast<int>(beta.size());
  Sampled s;
  s.n = n;
  Eigen::VectorXd u(m);
  for (int k = 0; k < n; ++k) {
    for (int i = 0; i < m; ++i) u[i] = z(rng);
    const Eigen::VectorXd x = l * u;
    int failed = 0;
    for (int i = 0; i < m; ++i) failed += x[i] <= -beta[i];
    s.series += failed > 0;
    s.parallel += failed == m;
  }
  s.series /= n;
  s.parallel /= n;
  return s;
}

void expectContains(const Interval& i, double p, double se, const std::string& what) {
  EXPECT_LE(i.lower, p + 4 * se + kTol) << what;
  EXPECT_GE(i.upper, p - 4 * se - kTol) << what;
}

TEST(ImprovedBounds, PaperExampleAndTheOrderOfWidths) {
  const ComponentProbabilities p = paperSeries();
  const SeriesBounds classic = seriesBounds(p);
  const SeriesMethodBounds improved = seriesMethodBounds(p);
  const Interval lp = lpBounds(p, SystemStructure::series(static_cast<int>(p.pf.size()))).bounds;
  EXPECT_GE(classic.narrow_best_order.lower, classic.narrow.lower - kTol);
  EXPECT_GE(classic.narrow_best_order.lower, classic.narrow_decreasing_pf.lower - kTol);
  EXPECT_LE(improved.hunter.upper, classic.narrow.upper + kTol);
  for (const Interval& other :
       {classic.wide, classic.narrow, classic.narrow_best_order, improved.kounias, improved.hunter}) {
    EXPECT_GE(lp.lower, other.lower - 1e-12) << "LP is never wider";
    EXPECT_LE(lp.upper, other.upper + 1e-12) << "LP is never wider";
  }
  EXPECT_LT(lp.lower, lp.upper);
}

TEST(ImprovedBounds, TwoComponentsCollapseToTheExactValue) {
  Eigen::VectorXd beta(2);
  beta << 2.2, 2.9;
  for (double rho : {-0.6, 0.0, 0.7}) {
    const ComponentProbabilities p = normalComponentProbabilities(beta, commonCorrelation(2, rho));
    const double union_p = p.pf[0] + p.pf[1] - p.pf_pair(0, 1);
    const Interval series = lpBounds(p, SystemStructure::series(static_cast<int>(p.pf.size()))).bounds;
    const Interval parallel = lpBounds(p, SystemStructure::parallel(2)).bounds;
    EXPECT_NEAR(series.lower, union_p, 1e-13 * union_p);
    EXPECT_NEAR(series.upper, union_p, 1e-13 * union_p);
    EXPECT_NEAR(parallel.lower, p.pf_pair(0, 1), 1e-12 * p.pf_pair(0, 1) + 1e-18);
    EXPECT_NEAR(parallel.upper, p.pf_pair(0, 1), 1e-12 * p.pf_pair(0, 1) + 1e-18);
  }
}

TEST(ImprovedBounds, EveryBoundContainsTheSampledProbability) {
  std::mt19937_64 rng(404);
  std::uniform_real_distribution<double> beta_range(0.8, 2.2);
  for (int trial = 0; trial < 12; ++trial) {
    const int m = 3 + trial % 4;
    Eigen::VectorXd beta(m);
    for (int i = 0; i < m; ++i) beta[i] = beta_range(rng);
    const Eigen::MatrixXd rho = randomCorrelation(rng, m);
    const ComponentProbabilities p = normalComponentProbabilities(beta, rho);
    const Sampled s = sampleGaussian(beta, rho, 400000, 1000 + static_cast<std::uint64_t>(trial));
    const double se_s = std::sqrt(s.series * (1 - s.series) / s.n) + 1e-6;
    const double se_p = std::sqrt(s.parallel * (1 - s.parallel) / s.n) + 1e-6;
    const SeriesBounds classic = seriesBounds(p);
    const SeriesMethodBounds improved = seriesMethodBounds(p);
    const Interval lp_series = lpBounds(p, SystemStructure::series(static_cast<int>(p.pf.size()))).bounds;
    for (const auto& [name, interval] :
         std::vector<std::pair<std::string, Interval>>{{"wide", classic.wide},
                                                       {"narrow", classic.narrow},
                                                       {"best order", classic.narrow_best_order},
                                                       {"kounias", improved.kounias},
                                                       {"hunter", improved.hunter},
                                                       {"lp", lp_series}}) {
      expectContains(interval, s.series, se_s, "series " + name + " m=" + std::to_string(m));
      if (name != "lp") {
        EXPECT_GE(lp_series.lower, interval.lower - 1e-12) << name << " " << lp_series.lower - interval.lower;
        EXPECT_LE(lp_series.upper, interval.upper + 1e-12) << name << " " << lp_series.upper - interval.upper;
      }
    }
    const ParallelBounds eq27 = parallelBounds(p);
    const ParallelMethodBounds pm = parallelMethodBounds(p);
    const Interval lp_parallel = lpBounds(p, SystemStructure::parallel(m)).bounds;
    for (const auto& [name, interval] :
         std::vector<std::pair<std::string, Interval>>{{"wide", eq27.wide},
                                                       {"narrow", eq27.narrow},
                                                       {"best order", pm.narrow_best_order},
                                                       {"kounias", pm.kounias},
                                                       {"hunter", pm.hunter},
                                                       {"lp", lp_parallel}}) {
      expectContains(interval, s.parallel, se_p, "parallel " + name + " m=" + std::to_string(m));
    }
    // Hunter's spanning tree is never worse than Ditlevsen's upper bound in any order.
    std::vector<int> order(static_cast<std::size_t>(m));
    std::iota(order.begin(), order.end(), 0);
    for (int k = 0; k < 20; ++k) {
      std::shuffle(order.begin(), order.end(), rng);
      EXPECT_LE(hunterUpper(p), ditlevsenUpper(p, order) + kTol);
      EXPECT_GE(classic.narrow_best_order.lower, ditlevsenLower(p, order) - kTol);
      EXPECT_LE(classic.narrow_best_order.upper, ditlevsenUpper(p, order) + kTol);
    }
  }
}

// With three components the trivariate probability fixes every basic event: lp3 is the exact value
// P(union) = sum P_i - sum P_ij + P_123 (by the trivariate normal, an independent high-accuracy
// integration), and every other bound contains it.
TEST(ImprovedBounds, ThreeComponentsExactByTrivariateIntegration) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> beta_range(0.5, 3.5);
  for (int trial = 0; trial < 25; ++trial) {
    Eigen::VectorXd beta(3);
    for (int i = 0; i < 3; ++i) beta[i] = beta_range(rng);
    const Eigen::MatrixXd rho = randomCorrelation(rng, 3);
    const ComponentProbabilities p = normalComponentProbabilities(beta, rho);
    const TripleProbabilities t = normalTripleProbabilities(beta, rho);
    const double p123 = t.values[0];
    const double exact_union = p.pf.sum() - p.pf_pair(0, 1) - p.pf_pair(0, 2) - p.pf_pair(1, 2) + p123;
    const AllBounds all = allBounds(p, &t);
    for (const NamedInterval& n : all.series) {
      EXPECT_LE(n.interval.lower, exact_union * (1 + 1e-9) + 1e-15)
          << "series " << n.name() << " trial " << trial;
      EXPECT_GE(n.interval.upper, exact_union * (1 - 1e-9) - 1e-15)
          << "series " << n.name() << " trial " << trial;
      if (n.method == BoundMethod::kLp3) {
        EXPECT_NEAR(n.interval.lower, exact_union, 1e-9 * exact_union + 1e-15);
        EXPECT_NEAR(n.interval.upper, exact_union, 1e-9 * exact_union + 1e-15);
      }
    }
    for (const NamedInterval& n : all.parallel) {
      // Eq. 27's product lower bound assumes rho >= 0; skip it where some rho is negative.
      const bool product_assumed = n.method == BoundMethod::kWide || n.method == BoundMethod::kNarrow ||
                                   n.method == BoundMethod::kNarrowBestOrder ||
                                   n.method == BoundMethod::kKounias || n.method == BoundMethod::kHunter;
      if (!(product_assumed && !p.nonnegative_correlation)) {
        EXPECT_LE(n.interval.lower, p123 * (1 + 1e-9) + 1e-15)
            << "parallel " << n.name() << " trial " << trial;
      }
      EXPECT_GE(n.interval.upper, p123 * (1 - 1e-9) - 1e-15) << "parallel " << n.name() << " trial " << trial;
      if (n.method == BoundMethod::kLp3) {
        EXPECT_NEAR(n.interval.lower, p123, 1e-9 * p123 + 1e-15) << "trial " << trial;
      }
    }
    // lp3 is never wider than lp.
    const auto find = [](const std::vector<NamedInterval>& list, const std::string& m) {
      // by name, as the reports key them
      for (const NamedInterval& n : list) {
        if (n.name() == m) return n.interval;
      }
      return Interval{};
    };
    EXPECT_LE(find(all.series, "lp3").length(), find(all.series, "lp").length() + 1e-12);
  }
}

TEST(ImprovedBounds, GeneralSystems) {
  std::mt19937_64 rng(7);
  Eigen::VectorXd beta(3);
  beta << 1.1, 1.4, 1.7;
  const Eigen::MatrixXd rho = randomCorrelation(rng, 3);
  const ComponentProbabilities p = normalComponentProbabilities(beta, rho);
  // 2-out-of-3:G fails when two or more fail; cut sets {0}, {1, 2}; link sets {0, 1}, {0, 2}.
  const Interval two_of_three = lpBounds(p, SystemStructure::kOutOfN(2, 3)).bounds;
  const Interval cuts = lpBounds(p, SystemStructure::cutSets(3, {{0}, {1, 2}})).bounds;
  const Interval links = lpBounds(p, SystemStructure::linkSets(3, {{0, 1}, {0, 2}})).bounds;
  // {0} or {1,2} failing is the same event as every path {0,1}, {0,2} broken.
  EXPECT_NEAR(cuts.lower, links.lower, 1e-12);
  EXPECT_NEAR(cuts.upper, links.upper, 1e-12);
  // Sampled truth.
  const Eigen::MatrixXd l = rho.llt().matrixL();
  std::normal_distribution<double> z;
  double hits_2of3 = 0, hits_cut = 0;
  const int n = 400000;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d x = l * Eigen::Vector3d(z(rng), z(rng), z(rng));
    const bool f0 = x[0] <= -beta[0], f1 = x[1] <= -beta[1], f2 = x[2] <= -beta[2];
    hits_2of3 += (f0 + f1 + f2) >= 2;
    hits_cut += f0 || (f1 && f2);
  }
  for (const auto& [interval, hits] : {std::pair{two_of_three, hits_2of3}, std::pair{cuts, hits_cut}}) {
    const double q = hits / n, se = std::sqrt(q * (1 - q) / n) + 1e-6;
    expectContains(interval, q, se, "general system");
  }
}

TEST(ImprovedBounds, LimitsAndBadInput) {
  Eigen::VectorXd beta = Eigen::VectorXd::Constant(17, 3.0);
  const ComponentProbabilities p = normalComponentProbabilities(beta, commonCorrelation(17, 0.5));
  EXPECT_THROW(lpBounds(p, SystemStructure::series(static_cast<int>(p.pf.size()))), InputError);
  // Inconsistent information: P_12 larger than P_1.
  ComponentProbabilities bad = paperSeries();
  bad.pf_pair(0, 1) = bad.pf_pair(1, 0) = 2 * bad.pf[0];
  EXPECT_THROW(lpBounds(bad, SystemStructure::series(static_cast<int>(bad.pf.size()))), InputError);
  // More than 8 components: the heuristic order, still valid.
  const Eigen::VectorXd b10 = Eigen::VectorXd::LinSpaced(10, 2.0, 3.0);
  const ComponentProbabilities p10 = normalComponentProbabilities(b10, commonCorrelation(10, 0.6));
  const SeriesBounds s10 = seriesBounds(p10);
  EXPECT_FALSE(s10.best_order_exhaustive);
  EXPECT_GE(s10.narrow_best_order.lower, s10.narrow_decreasing_pf.lower - kTol);
  EXPECT_LE(s10.narrow_best_order.upper, s10.narrow_decreasing_pf.upper + kTol);
}

// The O(1) triple index is the rank of (i, j, k) in the lexicographic enumeration of i < j < k < m.
TEST(ImprovedBounds, TripleIndexIsTheLexicographicRank) {
  for (int m = 3; m <= kMaxLpComponents; ++m) {
    std::size_t rank = 0;
    for (int i = 0; i < m; ++i) {
      for (int j = i + 1; j < m; ++j) {
        for (int k = j + 1; k < m; ++k) {
          ASSERT_EQ(TripleProbabilities::index(m, i, j, k), rank) << m << " " << i << " " << j << " " << k;
          ++rank;
        }
      }
    }
    EXPECT_EQ(rank, static_cast<std::size_t>(m * (m - 1) * (m - 2) / 6));
  }
}

// One component is both a series and a parallel system: each list keeps its own methods.
TEST(ImprovedBounds, OneComponentKeepsEachSystemsMethods) {
  ComponentProbabilities p =
      normalComponentProbabilities(Eigen::VectorXd::Constant(1, 2.5), Eigen::MatrixXd::Identity(1, 1));
  const AllBounds all = allBounds(p);
  auto has = [](const std::vector<NamedInterval>& list, BoundMethod m) {
    return std::any_of(list.begin(), list.end(), [m](const NamedInterval& n) { return n.method == m; });
  };
  EXPECT_TRUE(has(all.series, BoundMethod::kNarrowDecreasingPf));
  EXPECT_FALSE(has(all.parallel, BoundMethod::kNarrowDecreasingPf));
  for (const NamedInterval& n : all.parallel) {
    EXPECT_NEAR(n.interval.lower, p.pf[0], 1e-15) << n.name();
    EXPECT_NEAR(n.interval.upper, p.pf[0], 1e-15) << n.name();
  }
}

}  // namespace
}  // namespace mmrel
