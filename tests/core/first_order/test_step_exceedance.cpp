// Two steps of one arm along a task under the first-order model (core/step_exceedance.hpp): the new
// failures of the later step against closed forms and fixed-seed samples of the linearized model.
#include <cmath>
#include <cstdint>
#include <random>
#include <utility>

#include <Eigen/Eigenvalues>

#include <gtest/gtest.h>

#include <boost/math/special_functions/gamma.hpp>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/first_order/arm_reliability.hpp"
#include "mmrel/core/first_order/step_exceedance.hpp"
#include "paper_fixture.hpp"

namespace mmrel {
namespace {

// The paper's arm R1 at its desired configuration and after `step_deg` on joints 2 and 3.
std::pair<FirstOrderError, FirstOrderError> paperSteps(double step_deg) {
  const Scenario& s = test::paperScenario();
  const RobotSpec& robot = s.robots.at(s.arms[0].robot);
  Eigen::VectorXd later = s.arms[0].q;
  later[1] += degToRad(step_deg);
  later[2] -= degToRad(0.5 * step_deg);
  return {firstOrderError(robot.model(), robot.random, s.arms[0].q),
          firstOrderError(robot.model(), robot.random, later)};
}

double linearExact(const FirstOrderError& e, double delta) {
  return errorNormExceedance(e.eigenvalues, delta);
}

// {P(|u| <= delta < |w|), its standard error} from a fixed-seed sample of (u, w) ~ N(0, c), or with
// inflation > 1 importance-sampled from N(0, inflation c) with the likelihood ratio as weight.
std::pair<double, double> sampledOnlyLater(const Eigen::Matrix<double, 6, 6>& c, double delta, long samples,
                                           double inflation = 1.0) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(c);
  const Eigen::Matrix<double, 6, 6> root =
      std::sqrt(inflation) * eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  double sum = 0.0, sum2 = 0.0;
  Eigen::Matrix<double, 6, 1> z;
  for (long i = 0; i < samples; ++i) {
    for (int d = 0; d < 6; ++d) z[d] = normal(rng);
    const Eigen::Matrix<double, 6, 1> e = root * z;
    if (!(e.head<3>().norm() <= delta && e.tail<3>().norm() > delta)) continue;
    // phi_c(e) / phi_{inflation c}(e) = inflation^3 exp(-|z|^2 (inflation - 1) / 2) (rank 6).
    const double w = std::pow(inflation, 3.0) * std::exp(-0.5 * z.squaredNorm() * (inflation - 1.0));
    sum += w;
    sum2 += w * w;
  }
  const double n = static_cast<double>(samples), p = sum / n;
  return {p, std::sqrt(std::max(0.0, sum2 / n - p * p) / n)};
}

TEST(StepExceedance, TheChiSquareSurvivalIsTheRegularizedGammaFunction) {
  for (int r = 1; r <= 6; ++r)
    for (double x : {1e-3, 0.5, 3.0, 17.0, 80.0, 400.0}) {
      const double exact = boost::math::gamma_q(0.5 * r, 0.5 * x);
      EXPECT_NEAR(chiSquareSurvival(r, x) / exact, 1.0, 1e-13) << "r " << r << " x " << x;
    }
  EXPECT_EQ(chiSquareSurvival(4, 0.0), 1.0);
  EXPECT_THROW(chiSquareSurvival(7, 1.0), InputError);
}

// The pairs of steps: near-coincident steps of a smooth path (fixed clearances), and steps with
// fresh or AR(1)-correlated clearances, against a sample of the linearized model (4 standard errors;
// importance-sampled in the tail, P(|w| > delta) about 4e-3 and 6e-5), and both + only_later =
// P(|w| > delta) of the later step's linear-exact Pf.
TEST(StepExceedance, ConsecutiveStepsAgreeWithSamplesOfTheLinearizedModel) {
  struct Case {
    double step_deg, clearance_correlation;
  };
  const StepPairIntegrator integrator;
  for (double delta : {5.0, 12.0, 16.0})
    for (const Case& k : {Case{0.3, 1.0}, Case{3.0, 1.0}, Case{0.3, 0.0}, Case{0.3, 0.6}}) {
      const auto [earlier, later] = paperSteps(k.step_deg);
      const Eigen::Matrix<double, 6, 6> c = stepPairCovariance(earlier, later, k.clearance_correlation);
      const StepPairExceedance p = integrator(c, delta);
      EXPECT_EQ(p.rank, 6);
      EXPECT_GT(p.only_later, 0.0);
      EXPECT_LT(p.only_later_error, 0.1 * p.only_later) << "the integral must be informative";
      const auto [sampled, se] = sampledOnlyLater(c, delta, 4'000'000, delta > 10.0 ? 3.0 : 1.0);
      EXPECT_LT(se, 0.05 * sampled) << "the sample must be informative";
      EXPECT_NEAR(p.only_later, sampled, 4.0 * std::hypot(se, p.only_later_error))
          << "step " << k.step_deg << " deg, clearance correlation " << k.clearance_correlation;
      EXPECT_NEAR(p.both + p.only_later, linearExact(later, delta),
                  4.0 * std::hypot(p.both_error, p.only_later_error));
    }
}

TEST(StepExceedance, UncorrelatedStepsGiveTheProductAndIdenticalStepsNoNewFailure) {
  const auto [earlier, later] = paperSteps(20.0);
  const double delta = 2.2, pu = linearExact(earlier, delta), pw = linearExact(later, delta);
  Eigen::Matrix<double, 6, 6> c = stepPairCovariance(earlier, later, 1.0);
  c.topRightCorner<3, 3>().setZero();
  c.bottomLeftCorner<3, 3>().setZero();
  const StepPairExceedance apart = stepPairExceedance(c, delta);
  EXPECT_NEAR(apart.both, pu * pw, 4.0 * apart.both_error);
  EXPECT_NEAR(apart.only_later, (1.0 - pu) * pw, 4.0 * apart.only_later_error);

  const StepPairExceedance same = stepPairExceedance(stepPairCovariance(earlier, earlier, 1.0), delta);
  EXPECT_EQ(same.rank, 3);
  EXPECT_LT(same.only_later, 1e-12 * pu);
  EXPECT_NEAR(same.both, pu, 4.0 * same.both_error);
}

TEST(StepExceedance, BadInputIsAnErrorNamingIt) {
  const auto [earlier, later] = paperSteps(1.0);
  const Eigen::Matrix<double, 6, 6> c = stepPairCovariance(earlier, later, 1.0);
  auto message = [&](const Eigen::Matrix<double, 6, 6>& m, double delta, StepPairOptions o = {}) {
    try {
      stepPairExceedance(m, delta, o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(c, 0.0).find("delta"), std::string::npos);
  Eigen::Matrix<double, 6, 6> bad = c;
  bad(0, 0) = std::nan("");
  EXPECT_NE(message(bad, 1.0).find("finite"), std::string::npos);
  bad = c;
  bad(0, 0) = -1.0;
  EXPECT_NE(message(bad, 1.0).find("positive semi-definite"), std::string::npos);
  StepPairOptions few;
  few.qmc_points = 10;
  EXPECT_NE(message(c, 1.0, few).find("qmc_points"), std::string::npos);
}

}  // namespace
}  // namespace mmrel
