#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <nlohmann/json.hpp>
#include "mmrel/core/analysis/system_reliability.hpp"
#include "mmrel/core/base/error.hpp"
#include "mmrel/core/first_order/arm_reliability.hpp"
#include "mmrel/core/normal/normal.hpp"
#include "mmrel/mc/verify/verify.hpp"
#include "paper_fixture.hpp"
#include "scenario_json.hpp"

namespace mmrel {
namespace {

// P(chi^2_3 > x), written independently of the library.
double chi2Dof3Survival(double x) {
  return std::erfc(std::sqrt(x / 2)) + std::sqrt(2 * x / kPi) * std::exp(-x / 2);
}

TEST(ExpectedErrorNorm, ClosedForms) {
  // One non-zero eigenvalue: E|z| sqrt(l) = sqrt(2 l / pi).
  EXPECT_NEAR(expectedErrorNorm({0, 0, 4.0}), std::sqrt(8.0 / kPi), 1e-13);
  // Two equal: Rayleigh mean sigma sqrt(pi / 2).
  EXPECT_NEAR(expectedErrorNorm({0, 2.25, 2.25}), 1.5 * std::sqrt(kPi / 2), 1e-13);
  // Three equal: chi_3 mean 2 sqrt(2 / pi) sigma.
  EXPECT_NEAR(expectedErrorNorm({0.49, 0.49, 0.49}), 0.7 * 2 * std::sqrt(2 / kPi), 1e-13);
  EXPECT_EQ(expectedErrorNorm({0, 0, 0}), 0.0);
}

TEST(ExpectedErrorNorm, MatchesFixedSeedMonteCarloForAnAnisotropicError) {
  const Eigen::Vector3d l(0.04, 0.9, 3.1);
  std::mt19937_64 rng(17);
  std::normal_distribution<double> z;
  const int n = 2'000'000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double e =
        std::sqrt(l[0] * std::pow(z(rng), 2) + l[1] * std::pow(z(rng), 2) + l[2] * std::pow(z(rng), 2));
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / n, se = std::sqrt((sum2 / n - mean * mean) / n);
  EXPECT_NEAR(expectedErrorNorm(l), mean, 4 * se);  // 4 standard errors, fixed seed
}

TEST(LinearExact, ClosedFormsDownToOneInAQuadrillion) {
  for (double delta : {0.5, 2.0, 5.0, 8.0, 8.6}) {
    const double iso = chi2Dof3Survival(delta * delta);  // l = 1 in every direction
    EXPECT_NEAR(errorNormExceedance({1, 1, 1}, delta) / iso, 1.0, 1e-8) << delta;
    const double planar = std::exp(-delta * delta / 2);  // two equal, chi^2_2
    EXPECT_NEAR(errorNormExceedance({0, 1, 1}, delta) / planar, 1.0, 1e-8) << delta;
    const double line = std::erfc(delta / std::sqrt(2.0));  // one axis: 2 Phi(-delta)
    EXPECT_NEAR(errorNormExceedance({0, 0, 1}, delta) / line, 1.0, 1e-8) << delta;
  }
  EXPECT_LT(chi2Dof3Survival(8.6 * 8.6), 1e-14);  // the range reached above
}

TEST(LinearExact, SphericalAndCylindricalMethodsAgree) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> log_ratio(-4.0, 0.0);
  int far_tail_cases = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::Vector3d l(std::exp(log_ratio(rng) * 2.3), std::exp(log_ratio(rng)), 1.0);
    for (double delta : {0.3, 1.5, 3.0, 5.0, 7.0, 8.0, 8.6}) {
      const double a = errorNormExceedance(l, delta);
      const double b = errorNormExceedanceCylindrical(l, delta);
      if (a < 1e-300) continue;
      if (a < 1e-12) ++far_tail_cases;
      if (a < 1e-16) continue;
      EXPECT_NEAR(a / b, 1.0, 1e-8) << l.transpose() << " delta " << delta << " pf " << a;
    }
  }
  EXPECT_GT(far_tail_cases, 10);
}

TEST(LinearExact, BadInput) {
  EXPECT_THROW(errorNormExceedance({1, 1, 1}, -1.0), InputError);
  EXPECT_THROW(errorNormExceedance({1, NAN, 1}, 1.0), InputError);
  EXPECT_THROW(expectedErrorNorm({-1, 1, 1}), InputError);
  EXPECT_EQ(errorNormExceedance({0, 0, 0}, 1.0), 0.0);
}

RobotSpec robotWithClearance(double clearance_deg) {
  RobotSpec r = test::paperScenario().robots.at("six-axis");
  r.random.sigma_clearance.setConstant(degToRad(clearance_deg));
  return r;
}

TEST(ArmReliability, FosmIsTheExactMomentsOfTheFirstOrderError) {
  const Scenario& s = test::paperScenario();
  const RobotSpec& robot = s.robots.at("six-axis");
  const ArmReliability r = analyzeArmReliability(robot.model(), robot.random, s.arms[0].q, s.delta);
  const double trace = r.error.covariance.trace();
  EXPECT_NEAR(r.fosm.mu_rho, s.delta - r.mean_error_mm, 1e-14);
  EXPECT_NEAR(r.fosm.sigma_rho * r.fosm.sigma_rho, trace - r.mean_error_mm * r.mean_error_mm, 1e-12);
  EXPECT_NEAR(r.fosm.beta, r.fosm.mu_rho / r.fosm.sigma_rho, 1e-14);
  EXPECT_NEAR(r.fosm.pf, normalCdf(-r.fosm.beta), 1e-16);
  // docs/reproduction.md: with a 0.5 deg clearance the position error is about 5 mm, Pf near 0.85.
  EXPECT_NEAR(r.mean_error_mm, 5.0, 1.0);
  EXPECT_GT(r.linear_exact.pf, 0.75);
  EXPECT_LT(r.linear_exact.pf, 0.95);
}

// docs/reproduction.md, "What the normal approximation costs": the same model at smaller clearances.
TEST(ArmReliability, SmallClearancesAsInReproductionTable) {
  const Scenario& s = test::paperScenario();
  struct Row {
    double clearance;
    int arm;
    double beta, fosm_pf, sampled_pf;
  };
  // Sampled Pf: 2e6 samples of the first-order model, so a relative standard error of
  // 1/sqrt(2e6 Pf); the linear-exact Pf must lie within 4 of them.
  for (const Row& row : {Row{0.1, 0, 2.84, 2.2e-3, 9.3e-3}, Row{0.1, 1, 1.97, 2.4e-2, 4.6e-2},
                         Row{0.05, 0, 5.54, 1.5e-8, 3.9e-5}, Row{0.05, 2, 6.00, 9.7e-10, 4.5e-6}}) {
    const RobotSpec robot = robotWithClearance(row.clearance);
    const ArmReliability r = analyzeArmReliability(robot.model(), robot.random, s.arms[row.arm].q, s.delta);
    EXPECT_NEAR(r.fosm.beta, row.beta, 0.006) << row.clearance << " R" << row.arm + 1;
    EXPECT_NEAR(r.fosm.pf / row.fosm_pf, 1.0, 0.05) << row.clearance << " R" << row.arm + 1;
    const double se =
        row.sampled_pf / std::sqrt(2e6 * row.sampled_pf) + 0.05 * row.sampled_pf;  // + print rounding
    EXPECT_NEAR(r.linear_exact.pf, row.sampled_pf, 4 * se) << row.clearance << " R" << row.arm + 1;
    EXPECT_NEAR(normalCdf(-r.linear_exact.beta), r.linear_exact.pf, 1e-12 * r.linear_exact.pf);
  }
}

// dPf/dl_i against central differences of Pf itself (step 1e-4 of l_i: truncation ~1e-8 relative,
// the quadrature's 1e-12 divided by the step ~1e-8), from the middle of the distribution to 1e-13.
TEST(LinearExact, GradientMatchesCentralDifferences) {
  struct Case {
    Eigen::Vector3d l;
    double delta;
  };
  for (const Case& c : {Case{{0.3, 1.0, 2.0}, 2.0}, Case{{2.0, 0.3, 1.0}, 4.0}, Case{{0.05, 0.2, 0.5}, 5.0},
                        Case{{1.0, 1.0, 1.0}, 3.0}}) {
    const double pf = errorNormExceedance(c.l, c.delta);
    const Eigen::Vector3d gradient = errorNormExceedanceGradient(c.l, c.delta);
    for (int i = 0; i < 3; ++i) {
      const double h = 1e-4 * c.l[i];
      Eigen::Vector3d up = c.l, down = c.l;
      up[i] += h;
      down[i] -= h;
      const double central =
          (errorNormExceedance(up, c.delta) - errorNormExceedance(down, c.delta)) / (2 * h);
      EXPECT_GT(gradient[i], 0.0);
      EXPECT_NEAR(gradient[i] / central, 1.0, 1e-6)
          << "l " << c.l.transpose() << " delta " << c.delta << " i " << i << " pf " << pf;
    }
  }
  EXPECT_LT(errorNormExceedance({0.05, 0.2, 0.5}, 5.0), 1e-10);  // the tail case above is in the tail
}

// dPf/dsigma_k of arm R1 against central differences of analyzeArmReliability with sigma_k moved, at
// the paper's clearance (Pf ~ 0.85) and at 0.05 deg (Pf ~ 4e-5).
TEST(ArmReliability, SensitivitiesMatchCentralDifferences) {
  const Scenario& s = test::paperScenario();
  for (double clearance : {0.5, 0.05}) {
    const RobotSpec robot = robotWithClearance(clearance);
    const ArmReliability r = analyzeArmReliability(robot.model(), robot.random, s.arms[0].q, s.delta);
    const std::vector<InputSensitivity> sensitivities =
        linearExactSensitivities(r.error, robot.random, s.delta, r.linear_exact.pf);
    ASSERT_EQ(sensitivities.size(), 12u);  // R1's 12 inputs with sigma > 0
    double sum_elasticity = 0.0;
    for (const InputSensitivity& k : sensitivities) {
      auto pfWith = [&](double sigma) {
        RandomModel moved = robot.random;
        const int n = robot.model().dof();
        Eigen::VectorXd* kinds[3] = {&moved.sigma_a, &moved.sigma_d, &moved.sigma_clearance};
        (*kinds[k.input / n])[k.input % n] = sigma;
        return analyzeArmReliability(robot.model(), moved, s.arms[0].q, s.delta).linear_exact.pf;
      };
      const double h = 1e-3 * k.sigma;
      const double central = (pfWith(k.sigma + h) - pfWith(k.sigma - h)) / (2 * h);
      EXPECT_NEAR(k.dpf_dsigma, central, 1e-5 * std::abs(central) + 1e-9 * r.linear_exact.pf / k.sigma)
          << clearance << " " << k.name;
      EXPECT_NEAR(k.elasticity, k.sigma / r.linear_exact.pf * k.dpf_dsigma, 1e-12 * std::abs(k.elasticity));
      sum_elasticity += k.elasticity;
    }
    EXPECT_EQ(sensitivities.front().name, "a1");
    EXPECT_EQ(sensitivities.back().name, "clearance6");
    // Scaling every sigma by s is scaling delta by 1/s, so the elasticities sum to -(delta / Pf) dPf/ddelta.
    const double h = 1e-4 * s.delta;
    const double dpf_ddelta =
        (analyzeArmReliability(robot.model(), robot.random, s.arms[0].q, s.delta + h).linear_exact.pf -
         analyzeArmReliability(robot.model(), robot.random, s.arms[0].q, s.delta - h).linear_exact.pf) /
        (2 * h);
    EXPECT_NEAR(sum_elasticity, -s.delta / r.linear_exact.pf * dpf_ddelta, 1e-5 * std::abs(sum_elasticity))
        << clearance;
  }
}

TEST(ArmReliability, BadInput) {
  const RobotSpec& robot = test::paperScenario().robots.at("six-axis");
  EXPECT_THROW(analyzeArmReliability(robot.model(), robot.random, test::paperScenario().arms[0].q, 0.0),
               InputError);
  RandomModel bad = robot.random;
  bad.sigma_a[0] = -1;
  EXPECT_THROW(analyzeArmReliability(robot.model(), bad, test::paperScenario().arms[0].q, 2.5), InputError);
}

// Regressions of the hostile-input findings (issue "Hardening"): each failed, crashed or hung
// before its fix.
using nlohmann::json;
using test::paperScenarioJson;
using test::scenarioFrom;

// delta = 1e155: delta^2 overflows, and the chi-square tail of inf was inf * 0 = NaN, clipped to Pf = 1.
TEST(ArmReliability, LinearExactAtAnOverflowingDelta) {
  const Eigen::Vector3d eigenvalues(1.0, 2.0, 5.0);
  for (double delta : {1e155, 1e200, 1e308}) {
    EXPECT_EQ(errorNormExceedance(eigenvalues, delta), 0.0) << delta;
    EXPECT_EQ(errorNormExceedanceCylindrical(eigenvalues, delta), 0.0) << delta;
  }
  json j = paperScenarioJson();
  j["delta"] = 1e155;
  const mc::VerificationReport r = mc::verify(scenarioFrom(j), [] {
    mc::VerifyOptions o;
    o.analytic_only = true;
    return o;
  }());
  for (const ComponentReliability& arm : r.analytic.find(SystemKind::kSeries)->components) {
    EXPECT_EQ(arm.reliability.linear_exact.pf, 0.0) << arm.component.id.arm;
    EXPECT_EQ(arm.reliability.fosm.pf, 0.0) << arm.component.id.arm;
  }
}

}  // namespace
}  // namespace mmrel
