// Rare-event estimators on the system limit state: importance sampling at the design points and
// subset simulation against closed forms (one-joint arms) and against crude Monte Carlo where it is
// feasible (the paper's arm with a 0.05 deg clearance, Pf ~ 4e-5), within stated numbers of standard
// errors with fixed seeds; the control variate; determinism across thread counts.
#include <gtest/gtest.h>

#include <type_traits>

#include <cmath>

#include <nlohmann/json.hpp>
#include "mmrel/core/normal/bivariate_normal.hpp"
#include "mmrel/core/normal/normal.hpp"
#include "mmrel/mc/estimators/importance_sampling.hpp"
#include "mmrel/mc/estimators/rare_event.hpp"
#include "mmrel/mc/estimators/sampler.hpp"
#include "mmrel/mc/verify/verify.hpp"
#include "one_joint_arm.hpp"
#include "paper_fixture.hpp"
#include "scenario_json.hpp"
#include "test_support.hpp"

namespace mmrel::mc {
namespace {

using mmrel::test::oneJointArm;
using mmrel::test::oneJointPf;

VerificationSystem twoOneJointArms(double sigma_a, double sigma_b) {
  return mmrel::test::twoOneJointArms(sigma_a, sigma_b);
}

TEST(RareEvent, OneJointArmsMatchTheClosedFormsDownTo1e13) {
  // beta = 2 asin(delta / 2L) / sigma = 5.0 and 5.5: Pf_A = 5.7e-7, Pf_B = 7.6e-8, parallel 4.4e-14.
  const double sa = 2.0 * std::asin(10.0 / 1000.0) / 5.0, sb = 2.0 * std::asin(10.0 / 600.0) / 5.5;
  const VerificationSystem s = twoOneJointArms(sa, sb);
  const std::vector<ComponentFormAnalysis> forms = analyzeComponentForms(s);
  const double pa = oneJointPf(500.0, sa, 10.0), pb = oneJointPf(300.0, sb, 10.0);
  RareEventOptions o;
  RunControl run;
  run.seed = 3;
  struct Case {
    std::string figure;
    double exact;
  };
  for (const Case& c :
       {Case{"A", pa}, Case{"B'", pb}, Case{"series", pa + pb - pa * pb}, Case{"parallel", pa * pb}}) {
    const Estimate e = estimateFigure(s, *figureNamed(s, c.figure), forms, o, run);
    EXPECT_NEAR(e.p, c.exact, 3.0 * e.standard_error) << c.figure;
    EXPECT_LE(e.cov, o.importance.target_cov) << c.figure;
    EXPECT_GT(e.ess, 100.0) << c.figure;
    EXPECT_LE(e.interval.lower, c.exact) << c.figure;
    EXPECT_GE(e.interval.upper, c.exact) << c.figure;
  }
}

TEST(RareEvent, SubsetSimulationOnTheSystemLimitState) {
  const double sa = 2.0 * std::asin(10.0 / 1000.0) / 4.5, sb = 2.0 * std::asin(10.0 / 600.0) / 4.0;
  const VerificationSystem s = twoOneJointArms(sa, sb);
  const std::vector<ComponentFormAnalysis> forms = analyzeComponentForms(s);
  RareEventOptions o;
  RunControl run;
  o.estimator = Estimator::kSubsetSimulation;
  o.importance.target_cov = 0.1;
  run.seed = 8;
  const double exact = oneJointPf(500.0, sa, 10.0) * oneJointPf(300.0, sb, 10.0);  // 4.3e-10
  const Estimate e = estimateFigure(s, *figureNamed(s, "parallel"), forms, o, run);
  EXPECT_NEAR(e.p, exact, 3.0 * e.standard_error);
  EXPECT_LE(e.cov, 0.1);
  EXPECT_TRUE(std::isnan(e.ess));
}

TEST(RareEvent, CoupledArmsMatchTheBivariateClosedForm) {
  // Clearance-only one-joint arms with input coupling c: zeta_A = sqrt(c) Z + sqrt(1 - c) Z_A, so the
  // limit state samples a shared input too, and corr(zeta_A, zeta_B) = c. At beta 4.0 and 4.2,
  // P(|X| > ta, |Y| > tb) = 2 [Phi2(-ta, -tb; c) + Phi2(-ta, -tb; -c)] = 3.3e-7.
  const double c = 0.6, ta = 4.0, tb = 4.2;
  const double sa = 2.0 * std::asin(10.0 / 1000.0) / ta, sb = 2.0 * std::asin(10.0 / 600.0) / tb;
  const VerificationSystem s = mmrel::test::twoOneJointArms(sa, sb, c);
  const std::vector<ComponentFormAnalysis> forms = analyzeComponentForms(s);
  const double joint = 2.0 * (bivariateNormalCdf(-ta, -tb, c) + bivariateNormalCdf(-ta, -tb, -c));
  const double pa = oneJointPf(500.0, sa, 10.0), pb = oneJointPf(300.0, sb, 10.0);
  for (const Estimator estimator : {Estimator::kImportanceSampling, Estimator::kSubsetSimulation}) {
    RareEventOptions o;
    RunControl run;
    o.estimator = estimator;
    o.importance.target_cov = 0.05;
    run.seed = 12;
    for (const auto& [name, exact] :
         {std::pair{std::string("parallel"), joint}, std::pair{std::string("A"), pa},
          std::pair{std::string("series"), pa + pb - joint}}) {
      const Estimate e = estimateFigure(s, *figureNamed(s, name), forms, o, run);
      EXPECT_NEAR(e.p, exact, 3.0 * e.standard_error) << toString(estimator) << " " << name;
      EXPECT_LE(e.cov, o.importance.target_cov) << toString(estimator) << " " << name;
    }
  }
}

TEST(RareEvent, ControlVariateIsExactInExpectationAndReducesTheVariance) {
  // A short link (L = 20 mm, delta = 10 mm): the exact threshold 2 asin(delta / 2L) / sigma is 1 %
  // beyond the linearized delta / (L sigma), so the two indicators disagree on a thin shell.
  const double length = 20.0, sigma = 0.5 / 3.0;
  VerificationSystem s;
  s.delta = 10.0;
  s.arms = {oneJointArm("A", length, sigma)};
  s.components = {{ComponentId{0}, Eigen::VectorXd::Zero(1)}};
  s.systems = {System::series({ComponentId{0}})};
  const std::vector<ComponentFormAnalysis> forms = analyzeComponentForms(s);
  const SystemLimitState g(s, *figureNamed(s, "A"));
  const std::optional<LinearControl> control = linearControl(g, forms);
  ASSERT_TRUE(control.has_value());
  // The control's mean is the linear-exact Pf: for one joint P(|L sigma u| > delta) = 2 Phi(-3).
  EXPECT_NEAR(control->mean, 2.0 * normalSf(3.0), 1e-9 * control->mean);
  ImportanceOptions o;
  RunControl run;
  run.seed = 5;
  o.max_samples = 400'000;
  o.target_cov = 0.0;
  o.control_variate = true;
  // Crude sampling (no centres) with the control.
  const Estimate r = runImportanceSampling(g, ImportanceProposal{}, &*control, o, run);
  const ImportanceDetail& d = *r.importance();
  const double exact = oneJointPf(length, sigma, 10.0);
  EXPECT_TRUE(d.control_used);
  EXPECT_GE(d.control_discordant, 30u);
  EXPECT_NEAR(r.p, exact, 3.0 * r.standard_error);
  EXPECT_GT(d.variance_reduction, 5.0);
  EXPECT_NEAR(d.pf_plain, exact, 4.0 * d.standard_error_plain);
}

TEST(RareEvent, AgreesWithCrudeMonteCarloOnThePaperArm) {
  // The paper's system with clearance_sigma 0.05 deg; the arm R1 (Pf ~ 4.4e-5) and the series system.
  Scenario scenario = test::paperScenario();
  scenario.robots.at("six-axis").random.sigma_clearance *= 0.1;
  const VerificationSystem s = makeVerificationSystem(scenario, computeSystemGeometry(scenario));
  SamplerOptions crude_options;
  RunControl crude_options_run;
  crude_options.samples = std::uint64_t{1} << 24;
  crude_options_run.seed = 21;
  const SamplerSummary crude = runSampler(s, crude_options, crude_options_run);
  const std::vector<ComponentFormAnalysis> forms = analyzeComponentForms(s);
  for (const Estimator estimator : {Estimator::kImportanceSampling, Estimator::kSubsetSimulation}) {
    RareEventOptions o;
    RunControl run;
    o.estimator = estimator;
    run.seed = 4;
    o.importance.target_cov = estimator == Estimator::kImportanceSampling ? 0.02 : 0.08;
    for (const auto& [name, reference] :
         {std::pair{std::string("R1"), crude.component(0)},
          std::pair{std::string("series"), *crude.find(SystemKind::kSeries)}}) {
      const Estimate e = estimateFigure(s, *figureNamed(s, name), forms, o, run);
      const double combined = std::hypot(e.standard_error, reference.standard_error);
      EXPECT_NEAR(e.p, reference.p, 4.0 * combined) << toString(estimator) << " " << name;
    }
  }
}

TEST(RareEvent, BitIdenticalForAnyThreadCount) {
  const double sa = 2.0 * std::asin(10.0 / 1000.0) / 4.0;
  const VerificationSystem s = twoOneJointArms(sa, sa);
  const std::vector<ComponentFormAnalysis> forms = analyzeComponentForms(s);
  const System figure = *figureNamed(s, "parallel");
  RareEventOptions o;
  RunControl run;
  run.seed = 9;
  run.threads = 1;
  const Estimate one = estimateFigure(s, figure, forms, o, run);
  for (int threads : {2, 16}) {
    run.threads = threads;
    const Estimate other = estimateFigure(s, figure, forms, o, run);
    EXPECT_EQ(other.p, one.p);
    EXPECT_EQ(other.standard_error, one.standard_error);
    EXPECT_EQ(other.evaluations, one.evaluations);
  }
}

TEST(RareEvent, BadInputIsAClearError) {
  RareEventOptions r;
  r.max_samples_per_figure = 50;
  ASSERT_TRUE(r.validationError());
  EXPECT_EQ(r.validationError()->field, "max_samples_per_figure");
  EXPECT_EQ(r.validationError()->value, "50");
}

// Regressions of the hostile-input findings (issue "Hardening"): each failed, crashed or hung
// before its fix.
using nlohmann::json;
using test::paperScenarioJson;
using test::scenarioFrom;

// clearance_sigma 90 deg: every sample fails and the weighted mean was 1.00000007.
TEST(RareEvent, EstimatesStayProbabilities) {
  json j = paperScenarioJson();
  j["robots"]["six-axis"]["clearance_sigma"] = 90;
  mc::VerifyOptions o;
  mc::RunControl run;
  o.estimator = mc::Estimator::kImportanceSampling;
  o.setSamples(20000);
  run.seed = 1;
  const mc::VerificationReport r = mc::verify(scenarioFrom(j), o, run);
  bool clipped = false;
  for (const mc::FigureVerification& f : r.figures) {
    EXPECT_GE(f.estimate.p, 0.0) << f.figure.name;
    EXPECT_LE(f.estimate.p, 1.0) << f.figure.name;
    EXPECT_LE(f.estimate.interval.upper, 1.0) << f.figure.name;
    const mc::ImportanceDetail* importance = f.estimate.importance();
    ASSERT_NE(importance, nullptr);
    if (importance->clipped_to_unit_interval) {
      clipped = true;
      EXPECT_GT(importance->pf_plain, 1.0);  // the raw mean is kept
    }
  }
  EXPECT_TRUE(clipped);  // seed 1 gives raw means above 1 (R1: 1.00000007)
}

}  // namespace
}  // namespace mmrel::mc
