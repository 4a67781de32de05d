// The one estimate rule (mc/estimators/estimate.hpp): each check's p-value agrees with its verdict
// (outside exactly when the p-value is below 1 - confidence) for every estimator, values and intervals,
// with and without a stated error; the exact binomial p-value against a direct sum; an estimate taken
// to another confidence by its estimator's own interval; Sidak's per-check level.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mmrel/mc/estimators/estimate.hpp"
#include "mmrel/mc/verify/verify.hpp"

namespace mmrel::mc {
namespace {

Estimate normalEstimate(Estimator estimator, double p, double se, double confidence) {
  Estimate e;
  e.estimator = estimator;
  e.p = p;
  e.standard_error = se;
  e.cov = se / p;
  e.failures = 1000;
  e.samples = 100000;
  e.reliable = true;
  setConfidence(e, confidence);
  return e;
}

// Away from the interval's ends (where the p-value is 1 - confidence and rounding decides), the
// verdict is outside exactly when the p-value is below 1 - confidence.
void expectConsistent(const Estimate& e, const Interval& analytic, double error) {
  const double p = pValueOf(e, analytic, error);
  const double alpha = 1.0 - e.confidence;
  ASSERT_TRUE(p >= 0.0 && p <= 1.0) << p;
  if (std::abs(p - alpha) < 1e-6 * alpha) return;
  EXPECT_EQ(verdictOf(e, analytic, error) == Verdict::kOutside, p < alpha)
      << toString(e.estimator) << " p " << e.p << " [" << e.interval.lower << ", " << e.interval.upper
      << "] against [" << analytic.lower << ", " << analytic.upper << "] +- " << error << ": p-value " << p;
}

TEST(Estimate, APValueIsOutsideExactlyBelowOneMinusTheConfidence) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int outside = 0, total = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const double confidence = 0.5 + 0.4999 * unit(rng);
    const std::uint64_t n = 10 + static_cast<std::uint64_t>(5000 * unit(rng));
    const auto k = static_cast<std::uint64_t>(static_cast<double>(n) * unit(rng) * unit(rng));
    const Estimate crude = crudeEstimate(k, n, confidence);
    const double p = crude.p;
    const Estimate is = normalEstimate(Estimator::kImportanceSampling, std::max(p, 1e-3),
                                       0.01 + 0.05 * unit(rng), confidence);
    const Estimate subset =
        normalEstimate(Estimator::kSubsetSimulation, std::max(p, 1e-3), 0.01 + 0.05 * unit(rng), confidence);
    for (const Estimate* e : {&crude, &is, &subset}) {
      const double v = std::clamp(e->p + 0.2 * (unit(rng) - 0.5), 0.0, 1.0);
      const double w = std::clamp(v + 0.1 * unit(rng), 0.0, 1.0);
      const double error = unit(rng) < 0.5 ? 0.0 : 0.01 * unit(rng);
      expectConsistent(*e, {v, v}, error);
      expectConsistent(*e, {v, w}, error);
      outside += verdictOf(*e, {v, v}, error) == Verdict::kOutside;
      ++total;
    }
  }
  EXPECT_GT(outside, total / 10);  // both verdicts were exercised
  EXPECT_LT(outside, total);
}

TEST(Estimate, TheCrudePValueIsTheExactBinomialTest) {
  // k = 3 of n = 20 against v = 0.4: P(X <= 3) by direct sum, doubled.
  const double v = 0.4;
  double lower_tail = 0.0, term = std::pow(1.0 - v, 20);
  for (int x = 0; x <= 3; ++x) {
    lower_tail += term;
    term *= (20.0 - x) / (x + 1.0) * v / (1.0 - v);
  }
  const Estimate e = crudeEstimate(3, 20, 0.95);
  EXPECT_NEAR(pValueOf(e, {v, v}), 2.0 * lower_tail, 1e-13);
  EXPECT_EQ(pValueOf(e, {0.15, 0.15}), 1.0);                           // the estimate itself
  EXPECT_EQ(pValueOf(e, {0.1, 0.2}), 1.0);                             // an interval holding it
  EXPECT_NEAR(pValueOf(e, {0.3, v}), pValueOf(e, {0.3, 0.3}), 1e-15);  // its nearest end
  EXPECT_TRUE(std::isnan(pValueOf(e, {1.2, 1.2})));                    // not a probability
  EXPECT_EQ(pValueOf(crudeEstimate(0, 20, 0.95), {0.0, 0.0}), 1.0);
  EXPECT_NEAR(pValueOf(crudeEstimate(0, 20, 0.95), {0.1, 0.1}), 2.0 * std::pow(0.9, 20), 1e-14);
}

TEST(Estimate, SetConfidenceIsEachEstimatorsOwnInterval) {
  Estimate crude = crudeEstimate(30, 1000, 0.95);
  setConfidence(crude, 0.999);
  const Interval exact = clopperPearson(30, 1000, 0.999);
  EXPECT_EQ(crude.interval.lower, exact.lower);
  EXPECT_EQ(crude.interval.upper, exact.upper);
  EXPECT_EQ(crude.crude()->wilson.lower, wilsonInterval(30, 1000, 0.999).lower);
  EXPECT_EQ(crude.confidence, 0.999);
  const Estimate is = normalEstimate(Estimator::kImportanceSampling, 1e-4, 1e-5, 0.99);
  EXPECT_NEAR(is.interval.upper - is.p, 2.5758293035489 * 1e-5, 1e-15);
  const Estimate subset = normalEstimate(Estimator::kSubsetSimulation, 1e-4, 2e-5, 0.95);
  EXPECT_NEAR(subset.interval.lower, 1e-4 * (1.0 - 1.959963984540054 * 0.2), 1e-17);
  EXPECT_THROW(setConfidence(crude, 1.0), InputError);
  // Crude on the scalar path with the control variate: importance sampling's weighted mean with every
  // weight 1, its normal interval kept (not Clopper-Pearson on the raw count).
  Estimate control = normalEstimate(Estimator::kImportanceSampling, 0.3, 0.01, 0.95);
  control.estimator = Estimator::kCrude;
  control.detail = ImportanceDetail{};
  setConfidence(control, 0.99);
  EXPECT_NEAR(control.interval.lower, 0.3 - 2.5758293035489 * 0.01, 1e-14);
  EXPECT_NEAR(pValueOf(control, {0.28, 0.28}), 2.0 * 0.022750131948179, 1e-12);  // 2 Phi(-2)
}

TEST(Estimate, SidaksLevelMakesTheConfidenceFamilyWise) {
  EXPECT_EQ(perCheckConfidence(MultipleTesting::kSidak, 0.95, 1), 0.95);
  EXPECT_EQ(perCheckConfidence(MultipleTesting::kNone, 0.95, 11), 0.95);
  const double c = perCheckConfidence(MultipleTesting::kSidak, 0.95, 11);
  EXPECT_NEAR(std::pow(c, 11), 0.95, 1e-15);
  EXPECT_LT(c, 1.0 - 0.05 / 11);  // Sidak's level is a little less strict than Bonferroni's
  // Near 1 it keeps the per-check alpha that 1 - c rounds: 1e-12 over 1000 intervals is 1e-15 each.
  EXPECT_NEAR(1.0 - perCheckConfidence(MultipleTesting::kSidak, 1.0 - 1e-12, 1000), 1e-15, 1e-18);
}

}  // namespace
}  // namespace mmrel::mc
