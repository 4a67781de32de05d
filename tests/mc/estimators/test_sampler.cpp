// The Monte Carlo engine: estimates against exact values within 4 standard errors (fixed seeds),
// determinism across thread counts, interval coverage, option validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/first_order/arm_reliability.hpp"
#include "mmrel/core/normal/bivariate_normal.hpp"
#include "mmrel/core/normal/normal.hpp"
#include "mmrel/mc/engine/detail/kernel.hpp"
#include "mmrel/mc/estimators/sampler.hpp"
#include "one_joint_arm.hpp"
#include "paper_fixture.hpp"
#include "scalar_reference.hpp"
#include "test_support.hpp"

namespace mmrel::mc {
namespace {

using mmrel::test::oneJointArm;
using mmrel::test::oneJointPf;

void expectWithin4Se(const Estimate& e, double exact, const std::string& what) {
  const double se = std::sqrt(exact * (1.0 - exact) / static_cast<double>(e.samples));
  EXPECT_NEAR(e.p, exact, 4.0 * se) << what << ": " << e.failures << " / " << e.samples;
}

VerificationSystem twoIndependentOneJointArms(double coupling = 0.0) {
  return mmrel::test::twoOneJointArms(0.02, 0.03, coupling);
}

TEST(Sampler, OneJointArmMatchesTheClosedForm) {
  const VerificationSystem s = twoIndependentOneJointArms();
  SamplerOptions o;
  RunControl run;
  o.samples = 4'000'000;
  run.seed = 11;
  const SamplerSummary r = runSampler(s, o, run);
  const double pa = oneJointPf(500, 0.02, 10), pb = oneJointPf(300, 0.03, 10);
  expectWithin4Se(r.component(0), pa, "A");
  expectWithin4Se(r.component(1), pb, "B");
  expectWithin4Se(r.component(2), pa, "A'");
  // Independent arms: series and parallel are products.
  expectWithin4Se(*r.find(SystemKind::kSeries), 1 - (1 - pa) * (1 - pb), "series");
  expectWithin4Se(*r.find(SystemKind::kParallel), pa * pb, "parallel");
  expectWithin4Se(r.pair(0), pa * pb, "pair");
  EXPECT_EQ(r.samples, o.samples);
  EXPECT_EQ(r.stop_reason, StopReason::kSamples);
}

TEST(Sampler, RandomLinkLengthClosedForm) {
  VerificationSystem s;
  s.delta = 0.5;
  s.arms = {oneJointArm("L", 200.0, 0.0, 0.25)};
  s.components = {{ComponentId{0}, Eigen::VectorXd::Zero(1)}};
  s.systems = {System::series({ComponentId{0}})};
  SamplerOptions o;
  RunControl run;
  o.samples = 2'000'000;
  run.seed = 3;
  const SamplerSummary r = runSampler(s, o, run);
  expectWithin4Se(r.component(0), 2.0 * normalCdf(-0.5 / 0.25), "eps = |delta a|");
}

TEST(Sampler, CommonCauseCouplingGivesTheBivariateJointProbability) {
  // Clearance-only one-joint arms: E_i = {|zeta_i| > t_i}, and the coupling makes corr(zeta_A, zeta_B) = c.
  const double c = 0.6;
  const VerificationSystem s = twoIndependentOneJointArms(c);
  SamplerOptions o;
  RunControl run;
  o.samples = 4'000'000;
  run.seed = 5;
  const SamplerSummary r = runSampler(s, o, run);
  const double ta = 2 * std::asin(10.0 / 1000.0) / 0.02, tb = 2 * std::asin(10.0 / 600.0) / 0.03;
  // P(|X| > ta, |Y| > tb) = 2 [Phi2(-ta, -tb; c) + Phi2(-ta, -tb; -c)].
  const double joint = 2 * (bivariateNormalCdf(-ta, -tb, c) + bivariateNormalCdf(-ta, -tb, -c));
  expectWithin4Se(r.pair(0), joint, "coupled pair");
  expectWithin4Se(*r.find(SystemKind::kParallel), joint, "coupled parallel");
  expectWithin4Se(r.component(0), oneJointPf(500, 0.02, 10), "marginal unchanged");
  EXPECT_GT(r.pair(0).crude()->rho_implied, 0.1);
  EXPECT_GT(r.pair(0).crude()->g_correlation, 0.1);
}

TEST(Sampler, PaperArmWithSmallErrorsMatchesLinearExact) {
  // Small clearances and link deviations: the nonlinearity is below 1e-4 of the error, so the
  // exact probability of the first-order model is the true one to that precision.
  const Scenario& scenario = test::paperScenario();
  RobotSpec robot = scenario.robots.at("six-axis");
  robot.random.sigma_clearance.setConstant(degToRad(0.002));
  robot.random.sigma_a *= 0.05;
  robot.random.sigma_d *= 0.05;
  const ArmModel model = robot.model();
  const double delta = 0.05;
  const ArmReliability exact = analyzeArmReliability(model, robot.random, scenario.arms[0].q, delta);
  ASSERT_GT(exact.linear_exact.pf, 0.01);
  ASSERT_LT(exact.linear_exact.pf, 0.5);
  VerificationSystem s;
  s.delta = delta;
  s.arms = {{"R1", model, robot.random}};
  s.components = {{ComponentId{0}, scenario.arms[0].q}};
  s.systems = {System::series({ComponentId{0}})};
  SamplerOptions o;
  RunControl run;
  o.samples = 2'000'000;
  run.seed = 2024;
  const SamplerSummary r = runSampler(s, o, run);
  expectWithin4Se(r.component(0), exact.linear_exact.pf, "linear-exact");
  // The scalar reference path samples the same model.
  const ScalarReferenceCount ref =
      scalarReferenceFailures(model, robot.random, scenario.arms[0].q, delta, 400'000, 9);
  const double p_ref = static_cast<double>(ref.failures) / static_cast<double>(ref.samples);
  EXPECT_NEAR(p_ref, exact.linear_exact.pf,
              4 * std::sqrt(p_ref * (1 - p_ref) / static_cast<double>(ref.samples)));
}

TEST(Sampler, KernelNominalPositionIsForwardKinematics) {
  const Scenario& scenario = test::paperScenario();
  const VerificationSystem s = makeVerificationSystem(scenario, computeSystemGeometry(scenario));
  const BatchedKernel kernel(s, 1);
  for (std::size_t c = 0; c < s.components.size(); ++c) {
    const SampledArm& arm = s.arms[static_cast<std::size_t>(s.components[c].id.arm)];
    const Eigen::Vector3d p = toolPose(arm.model, s.components[c].q).translation();
    const auto k = kernel.nominalPosition(c);
    EXPECT_LT((p - Eigen::Vector3d(k[0], k[1], k[2])).norm(), 1e-10) << s.nameOf(s.components[c].id);
  }
}

// A clearance beyond the kernel's small-angle range (|zeta| > 1/8 rad) takes the full sincos of
// theta0 + zeta for that sample alone. Sigma 0.1 rad puts 21 % of the samples there; every sample's
// error must still be the one-joint closed form eps = 2 L |sin(zeta / 2)| of its own deviation.
TEST(Sampler, LargeClearancesStayExactSampleBySample) {
  VerificationSystem s;
  s.delta = 10.0;
  s.arms = {test::oneJointArm("A", 500.0, 0.1)};
  Eigen::VectorXd q(1);
  q << 0.3;
  s.components = {{ComponentId{0}, q}};
  s.systems = {System::series({ComponentId{0}})};
  const std::size_t n = 4096;
  std::vector<double> eps(n), deviations(3 * n);
  sampleErrorNorms(s, 0, eps, RunControl::of(11, 1), deviations);
  int large = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double zeta = deviations[3 * i + 2];
    large += std::abs(zeta) > 0.125;
    EXPECT_NEAR(eps[i], 1000.0 * std::abs(std::sin(zeta / 2)), 1e-10) << i << " zeta " << zeta;
  }
  EXPECT_GT(large, 600);
  // A 6-axis arm with a general twist (30 degrees) and 5-degree clearances against core's toolPoint.
  const Scenario& scenario = test::paperScenario();
  const RobotSpec& robot = scenario.robotOf(scenario.arms[0]);
  std::vector<DhLink> links;
  for (int j = 0; j < robot.model().dof(); ++j) links.push_back(robot.model().link(j));
  links[1].alpha = kPi / 6;
  RandomModel random = robot.random;
  random.sigma_clearance.setConstant(5.0 * kPi / 180.0);
  s.arms = {{"R", ArmModel(links, robot.model().tool()), random}};
  s.components = {{ComponentId{0}, scenario.arms[0].q}};
  const auto row = static_cast<std::size_t>(3 * links.size());
  std::vector<double> arm_eps(n), arm_deviations(n * row);
  sampleErrorNorms(s, 0, arm_eps, RunControl::of(12, 1), arm_deviations);
  const ArmModel& model = s.arms[0].model;
  const Eigen::Vector3d nominal = toolPoint(model, scenario.arms[0].q);
  const int dof = model.dof();
  for (std::size_t i = 0; i < n; i += 7) {
    ArmDeviation d{Eigen::VectorXd(dof), Eigen::VectorXd(dof), Eigen::VectorXd(dof)};
    for (int k = 0; k < 3 * dof; ++k) d.setStacked(k, arm_deviations[i * row + static_cast<std::size_t>(k)]);
    EXPECT_NEAR((toolPoint(model, scenario.arms[0].q, &d) - nominal).norm(), arm_eps[i], 1e-9) << i;
  }
}

// SampledModel::kLinear: each sampled error is the first-order model's J d of the same sample's
// deviations d (the paper's arms and followers at its sigmas), and its failure rate the linear-exact Pf
// within 4 standard errors.
TEST(Sampler, TheLinearModelSamplesTheFirstOrderError) {
  const Scenario& scenario = test::paperScenario();
  VerificationSystem s = makeVerificationSystem(scenario, computeSystemGeometry(scenario));
  s.sampled_model = SampledModel::kLinear;
  const std::size_t n = 20000;
  for (std::size_t c = 0; c < s.components.size(); ++c) {
    const Component& component = s.components[c];
    const SampledArm& arm = s.arms[static_cast<std::size_t>(component.id.arm)];
    const FirstOrderError first = firstOrderError(arm.model, arm.random, component.q);
    const auto row = static_cast<std::size_t>(3 * arm.model.dof());
    std::vector<double> eps(n), deviations(n * row);
    sampleErrorNorms(s, static_cast<int>(c), eps, RunControl::of(4, 2), deviations);
    for (std::size_t i = 0; i < n; i += 97) {
      const Eigen::Map<const Eigen::VectorXd> d(deviations.data() + i * row, static_cast<Eigen::Index>(row));
      EXPECT_NEAR((first.jacobian * d).norm(), eps[i], 1e-9) << s.nameOf(component.id) << " sample " << i;
    }
    const double pf = reliabilityOfError(first, s.delta).linear_exact.pf;
    const auto failures = std::count_if(eps.begin(), eps.end(), [&](double e) { return e > s.delta; });
    EXPECT_NEAR(static_cast<double>(failures) / n, pf, 4.0 * std::sqrt(pf * (1.0 - pf) / n))
        << s.nameOf(component.id);
  }
}

TEST(Sampler, ErrorNormsAreTheNumbersTheSamplerCounts) {
  const Scenario& scenario = test::paperScenario();
  VerificationSystem s = makeVerificationSystem(scenario, computeSystemGeometry(scenario));
  s.input_coupling = 0.3;  // the shared factors too
  SamplerOptions o;
  RunControl run;
  o.samples = 2 * (1 << 16) + 777;  // a partial last block and batch
  run.seed = 21;
  run.threads = 2;
  const SamplerSummary summary = runSampler(s, o, run);
  for (std::size_t c = 0; c < s.components.size(); ++c) {
    std::vector<double> eps(o.samples), again(o.samples);
    sampleErrorNorms(s, static_cast<int>(c), eps, RunControl::of(run.seed, 2));
    sampleErrorNorms(s, static_cast<int>(c), again, RunControl::of(run.seed, 1));
    EXPECT_EQ(eps, again) << "the thread count changed the numbers";
    const auto failures = static_cast<std::uint64_t>(
        std::count_if(eps.begin(), eps.end(), [&](double e) { return e > s.delta; }));
    EXPECT_EQ(failures, summary.component(c).failures) << s.nameOf(s.components[c].id);
    double sum_g = 0.0;
    for (double e : eps) sum_g += s.delta - e;
    EXPECT_NEAR(sum_g / static_cast<double>(o.samples), summary.component(c).crude()->mean_g, 1e-9);
  }
  // The deviations reproduce |e| through the scalar tool-point recursion (core's toolPoint).
  const int component = 3;  // a follower at its IK configuration
  const Component& comp = s.components[component];
  ASSERT_TRUE(comp.id.follower());
  const SampledArm& arm = s.arms[static_cast<std::size_t>(comp.id.arm)];
  const int n = arm.model.dof();
  const auto row = static_cast<std::size_t>(3 * n);
  std::vector<double> eps(500), deviations(500 * row);
  sampleErrorNorms(s, component, eps, RunControl::of(run.seed, 2), deviations);
  const Eigen::Vector3d nominal = toolPoint(arm.model, comp.q);
  for (std::size_t i = 0; i < eps.size(); i += 37) {
    ArmDeviation d{Eigen::VectorXd(n), Eigen::VectorXd(n), Eigen::VectorXd(n)};
    for (int k = 0; k < 3 * n; ++k) d.setStacked(k, deviations[i * row + static_cast<std::size_t>(k)]);
    EXPECT_NEAR((toolPoint(arm.model, comp.q, &d) - nominal).norm(), eps[i], 1e-9) << i;
  }
  std::vector<double> none(10);
  EXPECT_THROW(sampleErrorNorms(s, static_cast<int>(s.components.size()), none, RunControl::of(1)),
               InputError);
}

bool sameTally(const Tally& a, const Tally& b) {
  return a.samples == b.samples && a.component_failures == b.component_failures &&
         a.pair_failures == b.pair_failures && a.system_failures == b.system_failures && a.sum_g == b.sum_g &&
         a.sum_g2 == b.sum_g2 && a.sum_gg == b.sum_gg && a.score_sum == b.score_sum &&
         a.score_sum2 == b.score_sum2;
}

TEST(Sampler, BitIdenticalForAnyThreadCountAndRunToRun) {
  const Scenario& scenario = test::paperScenario();
  VerificationSystem s = makeVerificationSystem(scenario, computeSystemGeometry(scenario));
  s.input_coupling = 0.3;  // exercise the shared factors too
  SamplerOptions o;
  RunControl run;
  o.samples = 3 * (1 << 16) + 1000;  // a partial last block and batch
  run.seed = 77;
  run.threads = 1;
  o.sampled_sensitivities = true;
  const SamplerSummary one = runSampler(s, o, run);
  ASSERT_FALSE(one.tally.score_sum.empty());
  for (int threads : {2, 16, 1}) {
    run.threads = threads;
    const SamplerSummary other = runSampler(s, o, run);
    EXPECT_TRUE(sameTally(one.tally, other.tally)) << threads << " threads";
    EXPECT_EQ(one.system(0).interval.upper, other.system(0).interval.upper);
    EXPECT_EQ(one.pair(0).crude()->g_correlation, other.pair(0).crude()->g_correlation);
  }
  run.seed = 78;
  const SamplerSummary reseeded = runSampler(s, o, run);
  EXPECT_NE(one.tally.component_failures, reseeded.tally.component_failures);
  EXPECT_NE(one.tally.sum_g, reseeded.tally.sum_g);
}

// The sigma of one stacked input of an arm (a_1..a_n, d_1..d_n, clearance_1..clearance_n).
double& sigmaOf(RandomModel& random, int input) {
  const auto n = static_cast<int>(random.sigma_a.size());
  return input < n       ? random.sigma_a[input]
         : input < 2 * n ? random.sigma_d[input - n]
                         : random.sigma_clearance[input - 2 * n];
}

// Under the common cause the score of a pair's input is z_k (R^-1 z)_k - 1 over both arms: checked
// against an independent derivative, the central difference of the pair probability at sigma (1 +- h)
// with common random numbers (the same seed, the same samples: only the samples that change sides
// count), within 4 standard errors of the two together. Half the coupled pair's failures move with R1's
// clearance2, so both estimates resolve it to a few percent.
TEST(Sampler, ACoupledPairsSampledSensitivityEqualsACommonRandomNumberDifference) {
  const Scenario& scenario = test::paperScenario();
  VerificationSystem s = makeVerificationSystem(scenario, computeSystemGeometry(scenario));
  s.input_coupling = 0.5;
  s.delta *= 2.0;  // a pair probability of a few percent
  SamplerOptions o;
  RunControl run;
  o.samples = 1 << 21;
  run.seed = 5;
  run.threads = 2;
  o.sampled_sensitivities = true;
  const SamplerSummary r = runSampler(s, o, run);
  const Estimate& pair_estimate = r.pair(0);
  const std::pair<int, int> pair = s.pairs[0];
  ASSERT_GT(pair_estimate.failures, 5000u);
  ASSERT_LT(pair_estimate.p, 0.5);
  // The best-resolved input of the pair's first arm.
  const int arm = s.components[static_cast<std::size_t>(pair.first)].id.arm;
  const SampledSensitivity* best = nullptr;
  for (const SampledSensitivity& k : pair_estimate.sensitivities)
    if (k.arm == arm && (best == nullptr || std::abs(k.dpf_dsigma) / k.standard_error >
                                                std::abs(best->dpf_dsigma) / best->standard_error))
      best = &k;
  ASSERT_NE(best, nullptr);
  const double h = 0.1;
  const auto n = static_cast<std::size_t>(o.samples);
  auto pairFailures = [&](double scale) {
    VerificationSystem scaled = s;
    sigmaOf(scaled.arms[static_cast<std::size_t>(arm)].random, best->input) *= scale;
    std::vector<double> ea(n), eb(n);
    sampleErrorNorms(scaled, pair.first, ea, RunControl::of(6, 2));
    sampleErrorNorms(scaled, pair.second, eb, RunControl::of(6, 2));
    std::vector<std::uint8_t> failed(n);
    for (std::size_t i = 0; i < n; ++i) failed[i] = ea[i] > s.delta && eb[i] > s.delta ? 1 : 0;
    return failed;
  };
  const std::vector<std::uint8_t> up = pairFailures(1.0 + h), down = pairFailures(1.0 - h);
  double gained = 0.0, lost = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    gained += up[i] > down[i] ? 1.0 : 0.0;
    lost += up[i] < down[i] ? 1.0 : 0.0;
  }
  const double nd = static_cast<double>(n), mean = (gained - lost) / nd;
  const double se = std::sqrt(((gained + lost) / nd - mean * mean) / nd);
  const double difference = mean / (2.0 * h * best->sigma), difference_se = se / (2.0 * h * best->sigma);
  EXPECT_LT(best->standard_error, 0.1 * std::abs(best->dpf_dsigma));
  EXPECT_LT(difference_se, 0.1 * std::abs(difference));
  EXPECT_NEAR(best->dpf_dsigma, difference, 4.0 * std::hypot(best->standard_error, difference_se))
      << "input " << best->input << " of arm " << arm << ": " << gained << " gained, " << lost << " lost";
}

TEST(Sampler, ResultsDoNotDependOnWhereARunStops) {
  // A shorter run is a prefix of a longer one: the first blocks are the same samples.
  const VerificationSystem s = twoIndependentOneJointArms();
  SamplerOptions o;
  RunControl o_run;
  o.block_size = 1024;
  o.samples = 1024 * 10;
  const SamplerSummary shorter = runSampler(s, o, o_run);
  const BatchedKernel kernel(s, o_run.seed);
  KernelWorkspace w(kernel);
  Tally total, block;
  total.reset(kernel.componentCount(), kernel.pairCount(), kernel.systemCount());
  for (int b = 0; b < 10; ++b) {
    kernel.evaluate(static_cast<std::uint64_t>(b) * 1024, 1024, w, block);
    total.add(block);
  }
  EXPECT_TRUE(sameTally(shorter.tally, total));
}

TEST(Sampler, TargetRelativeHalfWidthStopsAtABlockBoundary) {
  const VerificationSystem s = twoIndependentOneJointArms();
  SamplerOptions o;
  o.samples = 100'000'000;
  o.block_size = 1 << 14;
  o.target_rel_halfwidth = 0.05;
  o.target = "A";
  const SamplerSummary r = runSampler(s, o);
  EXPECT_EQ(r.stop_reason, StopReason::kTarget);
  EXPECT_EQ(r.samples % o.block_size, 0u);
  EXPECT_LT(r.samples, o.samples);
  EXPECT_LE(r.component(0).relativeHalfWidth(), 0.05);
  EXPECT_EQ(r.target, "A");
}

TEST(Sampler, AResumedRunEqualsTheUninterruptedOneBitForBit) {
  const Scenario& scenario = test::paperScenario();
  const VerificationSystem s = makeVerificationSystem(scenario, computeSystemGeometry(scenario));
  SamplerOptions o;
  RunControl o_run;
  o.block_size = 1 << 12;
  o.samples = 200 * o.block_size + 100;  // 201 blocks: waves end at blocks 64, 128, 192 and 201
  o_run.seed = 31;
  o_run.threads = 2;
  o.sampled_sensitivities = true;  // the score sums are part of the state
  std::vector<SamplerCheckpoint> checkpoints;
  o_run.checkpoint = [&](const SamplerCheckpoint& c) { checkpoints.push_back(c); };
  const SamplerSummary full = runSampler(s, o, o_run);
  ASSERT_EQ(checkpoints.size(), 4u);
  EXPECT_EQ(checkpoints[0].next_block, 64u);
  EXPECT_EQ(checkpoints[3].next_block, 201u);
  EXPECT_TRUE(sameTally(checkpoints[3].tally, full.tally));
  for (std::size_t k = 0; k < checkpoints.size(); ++k) {
    SamplerOptions resumed = o;
    RunControl resumed_run = o_run;
    resumed_run.threads = 1;  // another thread count: the same numbers
    resumed_run.resume = checkpoints[k];
    std::vector<std::uint64_t> later;
    resumed_run.checkpoint = [&](const SamplerCheckpoint& c) { later.push_back(c.next_block); };
    const SamplerSummary r = runSampler(s, resumed, resumed_run);
    EXPECT_TRUE(sameTally(r.tally, full.tally)) << "from block " << checkpoints[k].next_block;
    EXPECT_EQ(r.blocks, full.blocks);
    EXPECT_EQ(r.stop_reason, StopReason::kSamples);
    EXPECT_EQ(r.system(0).interval.upper, full.system(0).interval.upper);
    EXPECT_EQ(later.size(), checkpoints.size() - 1 - k);  // the waves after it, and no others
  }
  // An interrupted run leaves its last checkpoint, and that resumes to the same run.
  SamplerOptions interrupted = o;
  RunControl interrupted_run = o_run;
  std::vector<SamplerCheckpoint> left;
  interrupted_run.checkpoint = [&](const SamplerCheckpoint& c) { left.push_back(c); };
  interrupted_run.interrupted = [&] { return left.size() == 2; };
  EXPECT_THROW(runSampler(s, interrupted, interrupted_run), Interrupted);
  ASSERT_EQ(left.size(), 2u);
  SamplerOptions resumed = o;
  RunControl resumed_run = o_run;
  resumed_run.checkpoint = nullptr;
  resumed_run.resume = left.back();
  EXPECT_TRUE(sameTally(runSampler(s, resumed, resumed_run).tally, full.tally));
}

TEST(Sampler, AResumedTargetRunStopsAtTheSameBlock) {
  const VerificationSystem s = twoIndependentOneJointArms();
  SamplerOptions o;
  RunControl o_run;
  o.samples = 100'000'000;
  o.block_size = 1 << 12;
  o.target_rel_halfwidth = 0.002;  // P_A = 0.32: about 2e6 samples, 8 waves
  o.target = "A";
  std::vector<SamplerCheckpoint> checkpoints;
  o_run.checkpoint = [&](const SamplerCheckpoint& c) { checkpoints.push_back(c); };
  const SamplerSummary full = runSampler(s, o, o_run);
  ASSERT_EQ(full.stop_reason, StopReason::kTarget);
  ASSERT_GE(checkpoints.size(), 2u);
  for (const SamplerCheckpoint& c : {checkpoints.front(), checkpoints.back()}) {
    SamplerOptions resumed = o;
    RunControl resumed_run = o_run;
    resumed_run.checkpoint = nullptr;
    resumed_run.resume = c;
    const SamplerSummary r = runSampler(s, resumed, resumed_run);
    EXPECT_TRUE(sameTally(r.tally, full.tally)) << "from block " << c.next_block;
    EXPECT_EQ(r.stop_reason, StopReason::kTarget);
    EXPECT_EQ(r.blocks, full.blocks);
  }
}

TEST(Sampler, ACheckpointOfAnotherRunIsRefusedNamingWhatDiffers) {
  const VerificationSystem s = twoIndependentOneJointArms();
  SamplerOptions o;
  RunControl o_run;
  o.block_size = 1 << 12;
  o.samples = 130 * o.block_size;
  std::vector<SamplerCheckpoint> checkpoints;
  o_run.checkpoint = [&](const SamplerCheckpoint& c) { checkpoints.push_back(c); };
  runSampler(s, o, o_run);
  o_run.checkpoint = nullptr;
  o_run.resume = checkpoints.front();
  const Scenario& scenario = test::paperScenario();
  const VerificationSystem paper = makeVerificationSystem(scenario, computeSystemGeometry(scenario));
  test::expectInputError([&] { runSampler(paper, o, o_run); }, {"resume", "4 components", "this run has 5"});
  SamplerOptions other = o;
  RunControl other_run = o_run;
  other.block_size = 1 << 13;
  test::expectInputError([&] { runSampler(s, other, other_run); },
                         {"resume", "block_size", "262144 samples in 64 blocks"});
  other = o;
  other_run = o_run;
  other_run.resume->tally.component_failures[1] = other_run.resume->tally.samples + 1;
  test::expectInputError([&] { runSampler(s, other, other_run); }, {"resume", "failures in 262144 samples"});
  other = o;
  other_run = o_run;
  other_run.resume->tally.sum_g2[0] = test::kInf;
  test::expectInputError([&] { runSampler(s, other, other_run); }, {"resume", "sums of g", "inf"});
  other = o;
  other_run = o_run;
  other.samples = 10 * o.block_size;
  test::expectInputError([&] { runSampler(s, other, other_run); },
                         {"resume", "next_block 64", "beyond this run's 10 blocks"});
}

TEST(Sampler, ClopperPearsonCoversInAtLeast93PercentOfRuns) {
  const VerificationSystem s = twoIndependentOneJointArms();
  const double pa = oneJointPf(500, 0.02, 10);
  SamplerOptions o;
  RunControl o_run;
  o.samples = 4096;
  o.block_size = 4096;
  o_run.threads = 1;
  int covered = 0;
  const int runs = 500;
  for (int run = 0; run < runs; ++run) {
    o_run.seed = 1000 + static_cast<std::uint64_t>(run);
    const SamplerSummary r = runSampler(s, o, o_run);
    covered += r.component(0).interval.contains(pa);
  }
  EXPECT_GE(covered, runs * 93 / 100) << covered << " of " << runs;
}

TEST(Sampler, ZeroFailuresGiveAValidUpperLimit) {
  VerificationSystem s = twoIndependentOneJointArms();
  s.delta = 400.0;  // 20 sigma: never fails
  SamplerOptions o;
  o.samples = 10000;
  const SamplerSummary r = runSampler(s, o);
  EXPECT_EQ(r.component(0).failures, 0u);
  EXPECT_EQ(r.component(0).interval.lower, 0.0);
  EXPECT_NEAR(r.component(0).interval.upper, 1 - std::pow(0.025, 1.0 / 10000), 1e-12);
  EXPECT_GT(r.component(0).crude()->wilson.upper, 0.0);
}

TEST(Sampler, BadOptionsAreClearErrors) {
  const VerificationSystem s = twoIndependentOneJointArms();
  SamplerOptions o;
  RunControl o_run;
  o.samples = 0;
  ASSERT_TRUE(o.validationError());
  EXPECT_EQ(o.validationError()->field, "samples");
  EXPECT_EQ(o.validationError()->value, "0");
  EXPECT_THROW(runSampler(s, o, o_run), InputError);
  o = SamplerOptions{};
  o.confidence = 1.0;
  ASSERT_TRUE(o.validationError());
  EXPECT_EQ(o.validationError()->field, "confidence");
  EXPECT_EQ(o.validationError()->value, "1");
  o.confidence = 0.0;
  EXPECT_FALSE(o.isValid());
  o = SamplerOptions{};
  o_run.threads = -1;  // a run control's constraint, checked by every estimator
  ASSERT_TRUE(o_run.validationError());
  EXPECT_EQ(o_run.validationError()->field, "threads");
  EXPECT_EQ(o_run.validationError()->message(), "threads: must be >= 0 (0: all cores), got -1");
  EXPECT_THROW(runSampler(s, o, o_run), InputError);
  o_run.threads = 0;
  o = SamplerOptions{};
  o.target = "nope";
  o.target_rel_halfwidth = 0.1;
  EXPECT_THROW(runSampler(s, o, o_run), InputError);
}

TEST(Sampler, AHandBuiltSystemThatBreaksAConstraintIsRefusedByName) {
  // Research code may build a VerificationSystem without a scenario; validate() (run by every
  // estimator) names what is wrong before anything is sampled.
  struct Case {
    std::function<void(VerificationSystem&)> breakIt;
    std::vector<std::string> message;
  };
  const std::vector<Case> cases = {
      {[](VerificationSystem& s) { s.delta = test::kNan; }, {"delta", "nan"}},
      {[](VerificationSystem& s) { s.input_coupling = 1.0; }, {"correlation.input_coupling", "[0, 1)", "1"}},
      {[](VerificationSystem& s) { s.systems.clear(); }, {"no component to sample"}},
      {[](VerificationSystem& s) { s.arms[1].random.sigma_d[0] = -1.0; }, {"sigma.d[0]", "-1"}},
      {[](VerificationSystem& s) { s.arms[0].random.sigma_a.resize(2); },
       {"sigma.a", "expected 1 values, got 2"}},
      {[](VerificationSystem& s) { s.arms[0].random.sigma_clearance[0] = 2.0; },
       {"arm \"A\" clearance_sigma[0]", "<= 90 deg"}},
      {[](VerificationSystem& s) { s.components[1].id.arm = 7; },
       {"component 1", "bad arm index 7", "2 arms"}},
      {[](VerificationSystem& s) { s.components[2].q.resize(3); }, {"component \"A'\"", "wrong length"}},
      {[](VerificationSystem& s) { s.components[3].q[0] = test::kInf; }, {"component \"B'\"", "not finite"}},
      {[](VerificationSystem& s) { s.systems[1].components[1].arm = 9; },
       {"system \"parallel\"", "arm #9'", "not sampled"}},
      {[](VerificationSystem& s) {
         s.systems[0].components.push_back(ComponentId{0, ComponentRole::kFollower});
       },
       {"system \"series\"", "got 3"}},
  };
  for (const Case& c : cases) {
    VerificationSystem s = twoIndependentOneJointArms();
    c.breakIt(s);
    test::expectInputError([&] { s.validate(); }, c.message);
    EXPECT_THROW(runSampler(s, SamplerOptions{}), InputError) << c.message.front();
  }
}

}  // namespace
}  // namespace mmrel::mc

namespace mmrel::mc {
namespace {

TEST(Estimators, ClopperPearsonAndWilsonKnownValues) {
  // k = 0: the upper limit solves (1 - p)^n = alpha / 2.
  const Interval zero = clopperPearson(0, 200, 0.95);
  EXPECT_EQ(zero.lower, 0.0);
  EXPECT_NEAR(zero.upper, 1 - std::pow(0.025, 1.0 / 200), 1e-14);
  // k = n mirrors it.
  const Interval all = clopperPearson(200, 200, 0.95);
  EXPECT_EQ(all.upper, 1.0);
  EXPECT_NEAR(all.lower, std::pow(0.025, 1.0 / 200), 1e-14);
  // The interval's ends are where the binomial tails equal alpha / 2 (k = 7, n = 50).
  const Interval mid = clopperPearson(7, 50, 0.9);
  auto tail_at_least = [](int k, int n, double p) {
    double sum = 0;
    for (int j = k; j <= n; ++j)
      sum += std::exp(std::lgamma(n + 1) - std::lgamma(j + 1) - std::lgamma(n - j + 1) + j * std::log(p) +
                      (n - j) * std::log1p(-p));
    return sum;
  };
  EXPECT_NEAR(tail_at_least(7, 50, mid.lower), 0.05, 1e-10);
  EXPECT_NEAR(1 - tail_at_least(8, 50, mid.upper), 0.05, 1e-10);
  const Interval w = wilsonInterval(7, 50, 0.9);
  EXPECT_LT(w.lower, 0.14);
  EXPECT_GT(w.upper, 0.14);
  EXPECT_THROW(clopperPearson(1, 0, 0.95), InputError);
  EXPECT_THROW(crudeEstimate(1, 10, 1.5), InputError);
}

TEST(Estimators, Verdicts) {
  Estimate e;
  e.interval = {0.2, 0.3};
  e.reliable = true;
  EXPECT_EQ(verdictOf(e, {0.1, 0.4}), Verdict::kInside);
  EXPECT_EQ(verdictOf(e, {0.35, 0.4}), Verdict::kOutside);
  EXPECT_EQ(verdictOf(e, {0.25, 0.4}), Verdict::kUndecided);
  // A single value: inside when the interval contains it, else outside.
  EXPECT_EQ(verdictOf(e, {0.25, 0.25}), Verdict::kInside);
  EXPECT_EQ(verdictOf(e, {0.35, 0.35}), Verdict::kOutside);
  // No verdict without a reliable interval or a finite analytic value.
  EXPECT_EQ(verdictOf(e, {std::nan(""), 0.4}), Verdict::kUndecided);
  e.reliable = false;
  EXPECT_EQ(verdictOf(e, {0.1, 0.4}), Verdict::kUndecided);
  // A crude estimate's exact interval is always reliable, with no failure too.
  const Estimate none = crudeEstimate(0, 1000, 0.95);
  EXPECT_TRUE(none.reliable);
  EXPECT_EQ(verdictOf(none, {1e-4, 1e-4}), Verdict::kInside);
  EXPECT_EQ(verdictOf(none, {0.01, 0.01}), Verdict::kOutside);
}

TEST(Estimators, EstimatorNames) {
  for (Estimator e : {Estimator::kCrude, Estimator::kImportanceSampling, Estimator::kSubsetSimulation})
    EXPECT_EQ(parseName<Estimator>(toString(e)), e);
  EXPECT_FALSE(parseName<Estimator>("magic").has_value());
}

TEST(Estimators, ImpliedCorrelationInvertsPhi2) {
  for (double rho : {-0.5, 0.0, 0.3, 0.8, 0.95}) {
    const double pi = normalCdf(-2.0), pj = normalCdf(-2.5);
    const double pij = bivariateNormalCdf(-2.0, -2.5, rho);
    EXPECT_NEAR(impliedCorrelation(pi, pj, pij), rho, 1e-9) << rho;
  }
  EXPECT_TRUE(std::isnan(impliedCorrelation(0.01, 0.02, 0.0)));  // no joint failure: only a bound
  EXPECT_TRUE(std::isnan(impliedCorrelation(0.0, 0.02, 0.0)));
}

}  // namespace
}  // namespace mmrel::mc
