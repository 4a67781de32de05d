// Importance sampling with a given proposal on a system limit state: a defensive mixture centred at
// the two design points of a one-joint arm, and the defensive weight alone (crude sampling on the
// scalar path), against the closed form within stated numbers of standard errors, with fixed seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mmrel/core/normal/normal.hpp"
#include "mmrel/mc/engine/system.hpp"
#include "mmrel/mc/engine/system_limit_state.hpp"
#include "mmrel/mc/estimators/importance_sampling.hpp"
#include "one_joint_arm.hpp"
#include "test_support.hpp"

namespace mmrel::mc {
namespace {

// Arm A of twoOneJointArms (L = 500 mm, delta = 10 mm) fails when |u| > b, u its standardized
// clearance, b = 2 asin(delta / 2L) / sigma: Pf = 2 Phi(-b), with design points u* = +-b.
struct OneArm {
  double b;
  VerificationSystem system;
  explicit OneArm(double b_)
      : b(b_), system(test::twoOneJointArms(2.0 * std::asin(10.0 / 1000.0) / b_, 0.01)) {}
  double pf() const { return test::oneJointPf(500.0, 2.0 * std::asin(10.0 / 1000.0) / b, 10.0); }
};

ImportanceProposal designPoints(double b) {
  ImportanceProposal proposal;
  proposal.defensive_weight = 0.1;
  for (double sign : {-1.0, 1.0}) proposal.centres.push_back({Eigen::VectorXd::Constant(1, sign * b), 0.45});
  return proposal;
}

TEST(ImportanceSampling, TheDesignPointMixtureMatchesTheClosedFormAt1e9) {
  const OneArm arm(6.0);  // Pf = 1.97e-9
  const SystemLimitState g(arm.system, *figureNamed(arm.system, "A"));
  ASSERT_EQ(g.dimension(), 1);
  ImportanceOptions o;
  o.max_samples = 200'000;
  RunControl run;
  run.seed = 11;
  const Estimate e = runImportanceSampling(g, designPoints(arm.b), nullptr, o, run);
  EXPECT_EQ(e.estimator, Estimator::kImportanceSampling);
  EXPECT_NEAR(e.p, arm.pf(), 3.0 * e.standard_error);
  EXPECT_LE(e.cov, o.target_cov);  // half the samples land beyond a design point
  EXPECT_TRUE(e.reliable);
  EXPECT_LE(e.interval.lower, arm.pf());
  EXPECT_GE(e.interval.upper, arm.pf());
  ASSERT_NE(e.importance(), nullptr);
  EXPECT_FALSE(e.importance()->clipped_to_unit_interval);
}

TEST(ImportanceSampling, TheDefensiveWeightAloneIsCrudeSampling) {
  const OneArm arm(2.0);  // Pf = 4.55e-2
  const SystemLimitState g(arm.system, *figureNamed(arm.system, "A"));
  ImportanceOptions o;
  o.max_samples = 100'000;
  o.target_cov = 0.0;
  RunControl run;
  run.seed = 5;
  const Estimate e = runImportanceSampling(g, ImportanceProposal{}, nullptr, o, run);
  EXPECT_NEAR(e.p, arm.pf(), 3.0 * e.standard_error);
  // Every weight is 1: the estimate is the failure fraction and its standard error the binomial one.
  EXPECT_EQ(e.samples, 100'000u);
  EXPECT_DOUBLE_EQ(e.p, static_cast<double>(e.failures) / static_cast<double>(e.samples));
  EXPECT_NEAR(e.standard_error, std::sqrt(e.p * (1.0 - e.p) / (e.samples - 1.0)), 1e-12);
}

// Found by the second hardening campaign: a confidence of 0.9999999999999999 (crude accepts it) threw
// boost's erfc_inv overflow, since 0.5 + c / 2 rounds to 1. z comes from the tail, (1 - c) / 2.
TEST(ImportanceSampling, AConfidenceNextToOneGivesAFiniteInterval) {
  const OneArm arm(4.0);
  const SystemLimitState g(arm.system, *figureNamed(arm.system, "A"));
  ImportanceOptions o;
  o.max_samples = 20'000;
  o.confidence = 0.9999999999999999;
  const Estimate e = runImportanceSampling(g, designPoints(arm.b), nullptr, o, RunControl::of(5));
  const double z = normalSfQuantile((1.0 - o.confidence) / 2.0);  // 8.29
  EXPECT_TRUE(std::isfinite(e.interval.upper));
  EXPECT_NEAR(e.interval.upper - e.p, z * e.standard_error, 1e-12 * e.p);
  EXPECT_LE(e.interval.lower, arm.pf());
  EXPECT_GE(e.interval.upper, arm.pf());
}

TEST(ImportanceSampling, BadInputIsAClearError) {
  const OneArm arm(3.0);
  const SystemLimitState g(arm.system, *figureNamed(arm.system, "A"));
  ImportanceProposal bad;
  bad.defensive_weight = 0.5;
  test::expectInputError([&] { runImportanceSampling(g, bad, nullptr, ImportanceOptions{}); },
                         {"weights must sum to 1", "0.5"});
  ImportanceOptions o;
  o.target_cov = -1.0;
  test::expectInputError([&] { runImportanceSampling(g, ImportanceProposal{}, nullptr, o); },
                         {"target_cov", "-1"});
}

}  // namespace
}  // namespace mmrel::mc
