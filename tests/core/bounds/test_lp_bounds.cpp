// The LP bounds (Boolean LP over the atoms of the components' events): the interior point method
// against the exact simplex, lp3 with triples, and inputs that stalled GLPK.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/bounds/bound_methods.hpp"
#include "mmrel/core/bounds/detail/boolean_lp.hpp"
#include "mmrel/core/bounds/lp_bounds.hpp"
#include "mmrel/core/bounds/system_bounds.hpp"
#include "mmrel/core/bounds/system_structure.hpp"

namespace mmrel {
namespace {

// The interior point method's bounds against the simplex's optima at m = 9 (130 rows) where the
// rational simplex confirmed them: never inside them, and within 1e-8 of them, for four structures, moderate
// and rare probabilities, a common and an uneven correlation.
TEST(LpBounds, TheInteriorPointBoundsLieJustOutsideTheExactOptima) {
  const int m = 9;
  std::mt19937_64 rng(5);
  Eigen::MatrixXd g =
      Eigen::MatrixXd::NullaryExpr(m, 3, [&] { return std::normal_distribution<>(0.0, 1.0)(rng); });
  Eigen::MatrixXd uneven = g * g.transpose() + Eigen::MatrixXd::Identity(m, m);
  const Eigen::VectorXd d = uneven.diagonal().cwiseSqrt().cwiseInverse();
  uneven = d.asDiagonal() * uneven * d.asDiagonal();
  uneven = (0.5 * (uneven + uneven.transpose())).eval();
  uneven.diagonal().setOnes();
  const std::vector<SystemStructure> structures = {
      SystemStructure::series(m), SystemStructure::parallel(m), SystemStructure::kOutOfN(m - 3, m),
      SystemStructure::cutSets(m, {{0, 1}, {2, 3, 4}, {5}, {6, 7, 8}})};
  int compared = 0, confirmed = 0;
  for (double b0 : {2.8, 5.0}) {
    for (const Eigen::MatrixXd& rho : {commonCorrelation(m, 0.8), uneven}) {
      const Eigen::VectorXd beta = Eigen::VectorXd::LinSpaced(m, b0, b0 + 0.5);
      const ComponentProbabilities p = normalComponentProbabilities(beta, rho);
      const TripleProbabilities t = normalTripleProbabilities(beta, rho);
      for (const SystemStructure& structure : structures) {
        const LpBoundsResult exact = lpBounds(p, structure, &t);
        ASSERT_EQ(exact.interior_point, !exact.exact);  // unconfirmed: widened to the certified bounds
        const detail::BooleanLp lp = detail::booleanLpOf(p, structure, &t);
        const detail::BooleanLpBound lower = detail::booleanLpBound(lp, false);
        const detail::BooleanLpBound upper = detail::booleanLpBound(lp, true);
        ASSERT_TRUE(lower.converged && upper.converged) << b0 << " " << structure.kindName();
        ++compared;
        // Only where the rational simplex confirmed the optima: a floating optimum of degenerate data
        // can lie inside the true one (uneven rho, 6 of 9: 1.7630e-7 against the certified 1.7741e-7,
        // whose primal point meets every row to 2e-16).
        if (!exact.exact) continue;
        ++confirmed;
        EXPECT_LE(lower.value, exact.bounds.lower) << b0 << " " << structure.kindName();
        EXPECT_GE(upper.value, exact.bounds.upper) << b0 << " " << structure.kindName();
        const double tolerance = 1e-8 * exact.bounds.upper;
        EXPECT_NEAR(lower.value, exact.bounds.lower, tolerance) << b0 << " " << structure.kindName();
        EXPECT_NEAR(upper.value, exact.bounds.upper, tolerance) << b0 << " " << structure.kindName();
      }
    }
  }
  EXPECT_EQ(compared, 16);
  EXPECT_GE(confirmed, 8);
  // Where the simplex is not confirmed, lpBounds reaches out to the certified bounds: 6 of 9 with the
  // uneven rho, whose floating maximum 1.7630e-7 lay inside the true 1.7741e-7.
  const Eigen::VectorXd beta = Eigen::VectorXd::LinSpaced(m, 2.8, 3.3);
  const ComponentProbabilities p = normalComponentProbabilities(beta, uneven);
  const TripleProbabilities t = normalTripleProbabilities(beta, uneven);
  const SystemStructure six_of_nine = SystemStructure::kOutOfN(m - 3, m);
  const LpBoundsResult r = lpBounds(p, six_of_nine, &t);
  const detail::BooleanLpBound certified =
      detail::booleanLpBound(detail::booleanLpOf(p, six_of_nine, &t), true);
  ASSERT_TRUE(certified.converged);
  if (!r.exact) {
    EXPECT_TRUE(r.interior_point);
    EXPECT_GE(r.bounds.upper, certified.value);
  }
  EXPECT_GT(r.bounds.upper, 1.774e-7);
}

// Beyond the reports' sizes lpBounds takes the interior point method for lp3: at m = 14 it must lie
// within lp (the pairs alone; the simplex) and be narrower, and inconsistent triples are still refused.
TEST(LpBounds, Lp3OfManyComponentsByTheInteriorPointMethod) {
  const int m = 14;
  const Eigen::VectorXd beta = Eigen::VectorXd::LinSpaced(m, 2.8, 3.3);
  const ComponentProbabilities p = normalComponentProbabilities(beta, commonCorrelation(m, 0.8));
  TripleProbabilities t = normalTripleProbabilities(beta, commonCorrelation(m, 0.8));
  for (const SystemStructure& structure : {SystemStructure::series(m), SystemStructure::kOutOfN(m - 2, m)}) {
    const LpBoundsResult lp3 = lpBounds(p, structure, &t);
    const LpBoundsResult lp = lpBounds(p, structure);
    EXPECT_TRUE(lp3.interior_point);
    EXPECT_FALSE(lp.interior_point);
    EXPECT_GE(lp3.bounds.lower, lp.bounds.lower - 1e-12);
    EXPECT_LE(lp3.bounds.upper, lp.bounds.upper + 1e-12);
    EXPECT_LT(lp3.bounds.length(), 0.9 * lp.bounds.length());
  }
  t.values[0] = 2.0 * p.pf_pair(0, 1);  // P(E1 E2 E3) above P(E1 E2)
  EXPECT_THROW(lpBounds(p, SystemStructure::series(m), &t), InputError);
}

// Regressions of the hostile-input findings (issue "Hardening"): each failed, crashed or hung
// before its fix.

// 13 components of probability about 0.85 (the paper's arms, repeated): GLPK's primal simplex stalled
// in one warm-started solve for over 100 s.
TEST(LpBounds, ThirteenLikelyFailuresFinish) {
  const double paper[] = {-1.030749, -1.014256, -0.400992};
  Eigen::VectorXd beta(13);
  for (int i = 0; i < 13; ++i) beta[i] = paper[i % 3];
  const ComponentProbabilities p = normalComponentProbabilities(beta, commonCorrelation(13, 0.8));
  const LpBoundsResult lp = lpBounds(p, SystemStructure::series(13));
  const SeriesBounds classic = seriesBounds(p);
  // The LP bounds are the narrowest the pairs allow: within Ditlevsen's best-order interval.
  EXPECT_GE(lp.bounds.lower, classic.narrow_best_order.lower - 1e-12);
  EXPECT_LE(lp.bounds.upper, classic.narrow_best_order.upper + 1e-12);
  EXPECT_LE(lp.bounds.lower, lp.bounds.upper);
}

// Found by fuzz_bounds: 8 components of probability 1/2 (beta 0) at rho 0.8 with triples took minutes
// in GLPK's rational simplex, whose numbers grow without end on these degenerate masters. Past its
// iteration limit the floating-point optimum stands, and the result says it is not confirmed.
TEST(LpBounds, DegenerateDataFinishUnconfirmed) {
  const int m = 8;
  const Eigen::VectorXd beta = Eigen::VectorXd::Zero(m);
  const Eigen::MatrixXd rho = commonCorrelation(m, 0.8);
  const ComponentProbabilities p = normalComponentProbabilities(beta, rho);
  const TripleProbabilities triples = normalTripleProbabilities(beta, rho);
  const LpBoundsResult lp3 = lpBounds(p, SystemStructure::series(m), &triples);
  EXPECT_FALSE(lp3.exact);
  const LpBoundsResult lp = lpBounds(p, SystemStructure::series(m));
  // Triples only narrow the interval; both lie within Ditlevsen's.
  EXPECT_GE(lp3.bounds.lower, lp.bounds.lower - 1e-9);
  EXPECT_LE(lp3.bounds.upper, lp.bounds.upper + 1e-9);
  const SeriesBounds classic = seriesBounds(p);
  EXPECT_GE(lp.bounds.lower, classic.narrow_best_order.lower - 1e-9);
  EXPECT_LE(lp.bounds.upper, classic.narrow_best_order.upper + 1e-9);
  // Ordinary data are still confirmed exactly.
  const ComponentProbabilities ordinary =
      normalComponentProbabilities(Eigen::Vector3d(2.8, 3.0, 3.2), commonCorrelation(3, 0.8));
  EXPECT_TRUE(lpBounds(ordinary, SystemStructure::series(3)).exact);
}

}  // namespace
}  // namespace mmrel
