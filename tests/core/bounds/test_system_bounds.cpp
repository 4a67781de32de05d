#include <gtest/gtest.h>

#include <cmath>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/bounds/system_bounds.hpp"
#include "mmrel/core/normal/bivariate_normal.hpp"
#include "mmrel/core/normal/normal.hpp"

namespace mmrel {
namespace {

// docs/reproduction.md: within 1e-4 relative of the printed values.
#define EXPECT_PAPER(value, printed) EXPECT_NEAR(value, printed, 1e-4 * std::abs(printed)) << #value

ComponentProbabilities paperSeries() {
  Eigen::VectorXd beta(3);
  beta << 3.0564, 3.1241, 3.0124;
  return normalComponentProbabilities(beta, commonCorrelation(3, 0.8));
}

ComponentProbabilities paperParallel() {
  Eigen::VectorXd beta(2);
  beta << 3.1534, 3.0426;
  return normalComponentProbabilities(beta, commonCorrelation(2, 0.8));
}

TEST(SystemBounds, Section41) {
  const ComponentProbabilities p = paperSeries();
  EXPECT_PAPER(p.pf[0], 1.120e-3);
  EXPECT_PAPER(p.pf[1], 0.8917e-3);
  EXPECT_PAPER(p.pf[2], 1.2959e-3);
  EXPECT_PAPER(p.pf_pair(0, 1), 2.6255e-4);
  EXPECT_PAPER(p.pf_pair(0, 2), 3.2606e-4);
  EXPECT_PAPER(p.pf_pair(1, 2), 2.8413e-4);
  const SeriesBounds s = seriesBounds(p);
  EXPECT_PAPER(s.wide.lower, 1.2959e-3);
  EXPECT_PAPER(s.wide.upper, 3.3042e-3);
  EXPECT_PAPER(s.narrow.lower, 2.4350e-3);
  EXPECT_PAPER(s.narrow.upper, 2.7192e-3);
  EXPECT_TRUE(s.wide_uses_product);
  // The decreasing-Pf order is R3, R1, R2; every ordering's interval lies inside the wide one, and the
  // best ordering's inside the given and the decreasing-Pf ones.
  EXPECT_EQ(s.decreasing_order, (std::vector<int>{2, 0, 1}));
  EXPECT_GE(s.narrow_decreasing_pf.lower, s.wide.lower);
  EXPECT_LE(s.narrow_decreasing_pf.upper, s.wide.upper);
  EXPECT_TRUE(s.best_order_exhaustive);
  for (const Interval& other : {s.narrow, s.narrow_decreasing_pf}) {
    EXPECT_GE(s.narrow_best_order.lower, other.lower);
    EXPECT_LE(s.narrow_best_order.upper, other.upper);
  }
}

TEST(SystemBounds, Section43) {
  const ComponentProbabilities p = paperParallel();
  EXPECT_PAPER(p.pf[1], 1.1727e-3);
  EXPECT_PAPER(p.pf_pair(0, 1), 2.5329e-4);
  const ParallelBounds b = parallelBounds(p);
  EXPECT_PAPER(b.wide.lower, 9.4621e-7);
  EXPECT_PAPER(b.wide.upper, 8.0685e-4);
  EXPECT_PAPER(b.narrow.lower, 9.4621e-7);
  EXPECT_PAPER(b.narrow.upper, 2.5329e-4);
  EXPECT_TRUE(b.narrow_upper_is_exact);
  EXPECT_DOUBLE_EQ(b.exact, p.pf_pair(0, 1));
}

TEST(SystemBounds, Table5Metrics) {
  const SeriesBounds s = seriesBounds(paperSeries());
  const ParallelBounds b = parallelBounds(paperParallel());
  // Interval lengths as printed to 3 significant digits.
  EXPECT_NEAR(s.wide.length(), 0.201e-2, 0.0005e-2);
  EXPECT_NEAR(s.narrow.length(), 0.284e-3, 0.0005e-3);
  EXPECT_NEAR(b.wide.length(), 0.806e-3, 0.0005e-3);
  // eta_series and lambda_wide at full precision agree with the printed percentages at their 2 decimals.
  EXPECT_NEAR(lengthReductionPercent(s.wide, s.narrow), 85.86, 0.015);
  EXPECT_NEAR(lengthReductionPercent(s.wide, b.wide), 59.86, 0.015);
  // eta_parallel and lambda_narrow come from the printed lengths 0.806 / 0.253 / 0.284
  // (docs/reproduction.md).
  EXPECT_NEAR(lengthReductionPercent({0, 0.806e-3}, {0, 0.253e-3}), 68.61, 0.005);
  EXPECT_NEAR(lengthReductionPercent({0, 0.284e-3}, {0, 0.253e-3}), 10.92, 0.005);
  // At full precision they are about 68.69 % and 11.2 % (docs/reproduction.md).
  EXPECT_NEAR(lengthReductionPercent(b.wide, b.narrow), 68.69, 0.01);
  EXPECT_NEAR(lengthReductionPercent(s.narrow, b.narrow), 11.2, 0.05);
  // The rounded form rounds both lengths to 3 significant digits first.
  EXPECT_NEAR(lengthReductionPercentRounded(s.wide, s.narrow), (2.01 - 0.284) / 2.01 * 100, 1e-9);
}

TEST(SystemBounds, BoundsContainTheExactProbability) {
  // Two components: P(E1 u E2) = P1 + P2 - P12 and P(E1 E2) = P12 exactly, any rho.
  for (double rho : {-0.9, -0.5, 0.0, 0.3, 0.8, 0.95}) {
    Eigen::VectorXd beta(2);
    beta << 2.1, 2.7;
    const ComponentProbabilities p = normalComponentProbabilities(beta, commonCorrelation(2, rho));
    const double union_p = p.pf[0] + p.pf[1] - p.pf_pair(0, 1);
    const SeriesBounds s = seriesBounds(p);
    const ParallelBounds b = parallelBounds(p);
    for (const Interval& i : {s.wide, s.narrow, s.narrow_decreasing_pf, s.narrow_best_order}) {
      EXPECT_LE(i.lower, union_p * (1 + 1e-12)) << rho;
      EXPECT_GE(i.upper, union_p * (1 - 1e-12)) << rho;
    }
    for (const Interval& i : {b.wide, b.narrow}) {
      EXPECT_LE(i.lower, p.pf_pair(0, 1) * (1 + 1e-12)) << rho;
      EXPECT_GE(i.upper, p.pf_pair(0, 1) * (1 - 1e-12)) << rho;
    }
    // Ditlevsen's bounds are exact for two components.
    EXPECT_NEAR(s.narrow.lower, union_p, 1e-15);
    EXPECT_NEAR(s.narrow.upper, union_p, 1e-15);
  }
  // Independent components: the product forms are exact.
  Eigen::VectorXd beta(4);
  beta << 1.0, 1.5, 2.0, 2.5;
  const ComponentProbabilities p = normalComponentProbabilities(beta, commonCorrelation(4, 0.0));
  double survive = 1.0;
  for (int i = 0; i < 4; ++i) survive *= 1 - p.pf[i];
  EXPECT_NEAR(seriesBounds(p).wide.upper, 1 - survive, 1e-15);
  EXPECT_NEAR(parallelBounds(p).wide.lower, p.pf.prod(), 1e-18);
}

TEST(SystemBounds, NegativeCorrelationUsesTheBoundsThatStayValid) {
  Eigen::VectorXd beta(3);
  beta << 1.2, 1.4, 1.6;
  Eigen::MatrixXd rho = commonCorrelation(3, 0.3);
  rho(0, 1) = rho(1, 0) = -0.4;
  const ComponentProbabilities p = normalComponentProbabilities(beta, rho);
  EXPECT_FALSE(p.nonnegative_correlation);
  const SeriesBounds s = seriesBounds(p);
  EXPECT_FALSE(s.wide_uses_product);
  EXPECT_DOUBLE_EQ(s.wide.upper, std::min(1.0, p.pf.sum()));
  EXPECT_FALSE(s.note.empty());
  const ParallelBounds b = parallelBounds(p);
  EXPECT_FALSE(b.lower_uses_product);
  EXPECT_DOUBLE_EQ(b.wide.lower, std::max(0.0, p.pf.sum() - 2.0));
}

TEST(SystemBounds, InputValidation) {
  Eigen::VectorXd beta(3);
  beta << 3.0, NAN, 3.0;
  EXPECT_THROW(normalComponentProbabilities(beta, commonCorrelation(3, 0.5)), InputError);
  beta << 3.0, 3.0, 3.0;
  EXPECT_THROW(normalComponentProbabilities(beta, commonCorrelation(3, 1.5)), InputError);
  EXPECT_THROW(normalComponentProbabilities(Eigen::VectorXd(0), Eigen::MatrixXd(0, 0)), InputError);
  Eigen::MatrixXd indefinite(3, 3);
  indefinite << 1, 0.9, -0.9, 0.9, 1, 0.9, -0.9, 0.9, 1;
  try {
    normalComponentProbabilities(beta, indefinite);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("positive semi-definite"), std::string::npos) << e.what();
  }
  Eigen::MatrixXd asymmetric = commonCorrelation(3, 0.5);
  asymmetric(0, 1) = 0.4;
  EXPECT_THROW(validateCorrelationMatrix(asymmetric), InputError);
}

// Regressions of the hostile-input findings (issue "Hardening"): each failed, crashed or hung
// before its fix.

// m = 400: the best-order search took 31 s (m^4 per round); it now ends at a budget of pair terms.
TEST(SystemBounds, BestOrderSearchEndsAtItsBudget) {
  const int m = 400;
  Eigen::VectorXd beta(m);
  for (int i = 0; i < m; ++i) beta[i] = 2.0 + 1.5 * ((i * 7919) % m) / m;
  const ComponentProbabilities p = normalComponentProbabilities(beta, commonCorrelation(m, 0.8));
  const DitlevsenOrdering best = ditlevsenBestOrder(p);
  EXPECT_TRUE(best.stopped_at_budget);
  EXPECT_FALSE(best.exhaustive);
  const SeriesBounds s = seriesBounds(p);
  EXPECT_TRUE(s.best_order_stopped_at_budget);
  // The search only improves on its start, the order of decreasing P_i.
  EXPECT_GE(s.narrow_best_order.lower, s.narrow_decreasing_pf.lower);
  EXPECT_LE(s.narrow_best_order.upper, s.narrow_decreasing_pf.upper);
  // A small system never reaches it.
  const ComponentProbabilities small =
      normalComponentProbabilities(beta.head(12), commonCorrelation(12, 0.8));
  EXPECT_FALSE(ditlevsenBestOrder(small).stopped_at_budget);
}

}  // namespace
}  // namespace mmrel
