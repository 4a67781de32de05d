// Joint failure probabilities of the first-order model (core/joint_exceedance.hpp) against closed forms
// and against fixed-seed samples of the linearized model.
#include <cmath>
#include <cstdint>
#include <random>
#include <tuple>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/non_central_chi_squared.hpp>
#include <boost/math/quadrature/tanh_sinh.hpp>
#include <boost/math/special_functions/gamma.hpp>

#include <nlohmann/json.hpp>

#include "mmrel/core/analysis/system_reliability.hpp"
#include "mmrel/core/base/error.hpp"
#include "mmrel/core/first_order/correlation.hpp"
#include "mmrel/core/first_order/detail/laplace_inversion.hpp"
#include "mmrel/core/first_order/joint_exceedance.hpp"
#include "mmrel/core/normal/bivariate_normal.hpp"
#include "mmrel/mc/validation/default_scenario.hpp"
#include "paper_fixture.hpp"

namespace mmrel {
namespace {

// Two isotropic 3-D errors with Cov(e_1, e_2) = rho I (unit variances): |e_1|^2 and |e_2|^2 form a
// bivariate chi-square whose survival function is the negative-binomial mixture
// sum_j w_j Q_{3+2j}(x / (1 - rho^2)) Q_{3+2j}(y / (1 - rho^2)), w_j = (1 - rho^2)^(3/2) (3/2)_j rho^(2j) /
// j!.
double isotropicPairExceedance(double rho, double delta) {
  const double r2 = rho * rho, x = delta * delta / (1.0 - r2);
  double total = 0.0, weight = std::pow(1.0 - r2, 1.5);
  for (int j = 0; j < 4000; ++j) {
    const double q = boost::math::gamma_q(1.5 + j, x / 2.0);
    total += weight * q * q;
    weight *= (1.5 + j) / (j + 1.0) * r2;
    if (weight * q < 1e-22 * total && j > 10) break;
  }
  return total;
}

Eigen::MatrixXd isotropicPair(double rho) {
  Eigen::MatrixXd c = Eigen::MatrixXd::Identity(6, 6);
  c.topRightCorner(3, 3) = rho * Eigen::Matrix3d::Identity();
  c.bottomLeftCorner(3, 3) = rho * Eigen::Matrix3d::Identity();
  return c;
}

TEST(JointExceedance, IsotropicPairsEqualTheBivariateChiSquareSeries) {
  for (double rho : {0.3, 0.5, 0.9}) {
    for (double delta : {1.5, 3.5, 6.0, 8.5}) {
      const double exact = isotropicPairExceedance(rho, delta);
      const JointExceedance j = jointErrorNormExceedance(isotropicPair(rho), delta);
      EXPECT_EQ(j.method, JointExceedanceMethod::kProductRule);
      EXPECT_EQ(j.status, JointExceedanceStatus::kConverged);
      EXPECT_LE(j.relative_error, 1e-6);
      EXPECT_NEAR(j.probability / exact, 1.0, 1e-6) << "rho " << rho << " delta " << delta;
      // The stated error holds (above the ray rules' floor of about 1e-8).
      EXPECT_LE(std::abs(j.probability / exact - 1.0), j.relative_error + 1e-8) << "rho " << rho;
    }
  }
}

// Three isotropic 3-D errors with Cov(e_a, e_b) = rho I (unit variances) share a common factor, e_b =
// sqrt(rho) z_0 + sqrt(1 - rho) z_b: given z_0 the |e_b|^2 / (1 - rho) are independent noncentral chi-squares
// (3 degrees of freedom, noncentrality rho |z_0|^2 / (1 - rho)), so the triple is a 1-D integral over
// |z_0|^2 ~ chi^2_3 (tanh-sinh; the chi^2_3 density is below 1e-300 beyond 1500).
double isotropicTripleExceedance(double rho, double delta) {
  const double x = delta * delta / (1.0 - rho);
  const boost::math::chi_squared chi3(3.0);
  auto integrand = [&](double t) {
    if (!(t > 0.0)) return 0.0;
    const boost::math::non_central_chi_squared shifted(3.0, rho * t / (1.0 - rho));
    const double q = boost::math::cdf(boost::math::complement(shifted, x));
    return boost::math::pdf(chi3, t) * q * q * q;
  };
  return boost::math::quadrature::tanh_sinh<double>().integrate(integrand, 0.0, 1500.0, 1e-13);
}

Eigen::MatrixXd isotropicTriple(double rho) {
  Eigen::MatrixXd c = Eigen::MatrixXd::Identity(9, 9);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      if (a != b) c.block<3, 3>(3 * a, 3 * b) = rho * Eigen::Matrix3d::Identity();
  return c;
}

TEST(JointExceedance, IsotropicTriplesEqualTheCommonFactorIntegral) {
  for (double rho : {0.3, 0.5, 0.9}) {
    for (double delta : {1.5, 3.5, 6.0, 8.5}) {  // P from 0.4 down to 1.5e-30
      const double exact = isotropicTripleExceedance(rho, delta);
      const JointExceedance j = jointErrorNormExceedance(isotropicTriple(rho), delta);
      EXPECT_EQ(j.method, JointExceedanceMethod::kLaplaceInversion);
      EXPECT_EQ(j.status, JointExceedanceStatus::kConverged) << "rho " << rho << " delta " << delta;
      EXPECT_LE(j.relative_error, 1e-6);
      EXPECT_NEAR(j.probability / exact, 1.0, 1e-6) << "rho " << rho << " delta " << delta;
      EXPECT_LE(std::abs(j.probability / exact - 1.0), j.relative_error + 1e-9) << "rho " << rho;
    }
  }
  // Beyond the doubles' range (every marginal underflows) the joint probability is 0, not a NaN.
  for (double delta : {60.0, 1e6}) {
    EXPECT_EQ(jointErrorNormExceedance(isotropicTriple(0.5), delta).probability, 0.0) << delta;
    EXPECT_EQ(jointErrorNormExceedance(isotropicPair(0.5), delta).probability, 0.0) << delta;
  }
}

// The first-order errors of the paper's arms at their desired configurations.
std::vector<FirstOrderError> paperErrors() {
  const Scenario& s = test::paperScenario();
  std::vector<FirstOrderError> errors;
  for (const auto& arm : s.arms) {
    const RobotSpec& robot = s.robots.at(arm.robot);
    errors.push_back(firstOrderError(robot.model(), robot.random, arm.q));
  }
  return errors;
}

Eigen::MatrixXd paperCovariance(const std::vector<int>& arms, double coupling,
                                const std::vector<int>& arm_of = {}) {
  static const std::vector<FirstOrderError> errors = paperErrors();
  std::vector<const FirstOrderError*> e;
  for (int a : arms) e.push_back(&errors[static_cast<std::size_t>(a)]);
  return jointErrorCovariance(e, arm_of.empty() ? arms : arm_of, coupling);
}

// The first-order error of the paper's arm `arm` with joints 2 and `other` moved by 0.3 and `by` rad
// (none: at its desired configuration): the same arm at another configuration.
FirstOrderError movedArmError(std::size_t arm, bool moved, int other = 0, double by = 0.0) {
  const Scenario& s = test::paperScenario();
  const RobotSpec& robot = s.robots.at(s.arms[arm].robot);
  Eigen::VectorXd q = s.arms[arm].q;
  if (moved) {
    q[1] += 0.3;
    q[other] += by;
  }
  return firstOrderError(robot.model(), robot.random, q);
}

// P(|e_b| > delta for every block) by sampling e ~ N(0, Sigma), or, with inflation > 1, by importance
// sampling from N(0, inflation Sigma) with the likelihood ratio as weight. Returns {estimate, standard
// error}.
std::pair<double, double> sampledExceedance(const Eigen::MatrixXd& sigma, double delta, double inflation,
                                            long samples, std::uint64_t seed) {
  const Eigen::Index n = sigma.rows();
  const Eigen::MatrixXd root = Eigen::LLT<Eigen::MatrixXd>(sigma).matrixL();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  const double log_ratio_scale = 0.5 * static_cast<double>(n) * std::log(inflation);
  double sum = 0.0, sum2 = 0.0;
  Eigen::VectorXd z(n);
  for (long i = 0; i < samples; ++i) {
    for (Eigen::Index d = 0; d < n; ++d) z[d] = normal(rng);
    const Eigen::VectorXd e = std::sqrt(inflation) * (root * z);
    bool all = true;
    for (Eigen::Index b = 0; b < n / 3 && all; ++b) all = e.segment<3>(3 * b).norm() > delta;
    if (!all) continue;
    // phi_Sigma(e) / phi_{inflation Sigma}(e) = inflation^(n/2) exp(-|z|^2 (inflation - 1) / 2).
    const double w = std::exp(log_ratio_scale - 0.5 * z.squaredNorm() * (inflation - 1.0));
    sum += w;
    sum2 += w * w;
  }
  const double mean = sum / static_cast<double>(samples);
  return {mean,
          std::sqrt((sum2 / static_cast<double>(samples) - mean * mean) / static_cast<double>(samples))};
}

TEST(JointExceedance, IndependentBlocksGiveTheProductOfTheMarginalsExactly) {
  const Eigen::MatrixXd c = paperCovariance({0, 1, 2}, 0.0);
  const std::vector<FirstOrderError> e = paperErrors();
  for (double delta : {2.5, 9.0}) {
    const JointExceedance j = jointErrorNormExceedance(c, delta);
    EXPECT_EQ(j.method, JointExceedanceMethod::kProduct);
    EXPECT_EQ(j.relative_error, 0.0);
    EXPECT_EQ(j.probability, errorNormExceedance(e[0].eigenvalues, delta) *
                                 errorNormExceedance(e[1].eigenvalues, delta) *
                                 errorNormExceedance(e[2].eigenvalues, delta));
  }
}

// A triple of one arm at two configurations (its two blocks correlated) and an independent arm: with a
// memo that holds the pair, the triple is the call without a memo bit for bit.
TEST(JointExceedance, AMemoOfThePairGivesTheTripleBitForBit) {
  const FirstOrderError first = movedArmError(1, false), second = movedArmError(1, true, 2, -0.2);
  const FirstOrderError other = paperErrors()[2];
  const Eigen::MatrixXd pair = jointErrorCovariance({&first, &second}, {0, 0}, 0.0);
  const Eigen::MatrixXd triple = jointErrorCovariance({&first, &second, &other}, {0, 0, 1}, 0.0);
  const double delta = 2.5;
  JointExceedanceMemo memo;
  const JointExceedance alone = jointErrorNormExceedance(pair, delta, {}, &memo);
  ASSERT_EQ(alone.method, JointExceedanceMethod::kProductRule);
  ASSERT_TRUE(memo.find(pair, delta));
  EXPECT_EQ(memo.find(pair, delta)->probability, alone.probability);
  EXPECT_FALSE(memo.find(pair, 2.6));
  const JointExceedance fresh = jointErrorNormExceedance(triple, delta);
  const JointExceedance remembered = jointErrorNormExceedance(triple, delta, {}, &memo);
  EXPECT_EQ(remembered.probability, fresh.probability);
  EXPECT_EQ(remembered.relative_error, fresh.relative_error);
  EXPECT_EQ(remembered.evaluations, fresh.evaluations);
  EXPECT_EQ(fresh.probability, alone.probability * errorNormExceedance(other.eigenvalues, delta));
}

// Anisotropic blocks with a vanishing cross-covariance (1e-12 of the blocks' scale): still a correlated
// pair, so the product rules integrate it, and the answer is the product of the exact marginals to 1e-6,
// from P near 0.7 down past 1e-15.
TEST(JointExceedance, AnisotropicPairsWithoutCorrelationGiveTheProductOfTheMarginals) {
  Eigen::MatrixXd c = paperCovariance({0, 1}, 0.0);
  c.block<3, 3>(0, 3) = 1e-12 * c.block<3, 3>(0, 0);
  c.block<3, 3>(3, 0) = c.block<3, 3>(0, 3).transpose();
  const std::vector<FirstOrderError> e = paperErrors();
  for (double delta : {1.5, 8.5, 16.0, 24.0, 30.0}) {
    const double product =
        errorNormExceedance(e[0].eigenvalues, delta) * errorNormExceedance(e[1].eigenvalues, delta);
    const JointExceedance j = jointErrorNormExceedance(c, delta);
    EXPECT_EQ(j.method, JointExceedanceMethod::kProductRule);
    EXPECT_EQ(j.status, JointExceedanceStatus::kConverged) << "delta " << delta;
    EXPECT_LE(j.relative_error, 1e-6) << "delta " << delta;
    EXPECT_NEAR(j.probability / product, 1.0, 1e-6) << "delta " << delta << " product " << product;
    EXPECT_LE(std::abs(j.probability / product - 1.0), j.relative_error + 1e-8) << "delta " << delta;
  }
}

// The check: P_ij of the paper's arms R1, R2 against a large fixed-seed sample of the linearized
// model (Gaussian e, no kinematics), within 4 standard errors, at P near 0.5, 1e-3 and 1e-8
// (importance-sampled), for couplings 0, 0.5 and 0.9.
TEST(JointExceedance, PairsOfThePaperArmsAgreeWithSamplesOfTheLinearizedModel) {
  struct Case {
    double delta, inflation;
  };
  const Case cases[] = {{2.0, 1.0}, {8.5, 1.0}, {16.0, 3.5}};
  for (double coupling : {0.0, 0.5, 0.9}) {
    const Eigen::MatrixXd c = paperCovariance({0, 1}, coupling);
    for (const Case& k : cases) {
      const JointExceedance j = jointErrorNormExceedance(c, k.delta);
      const auto [mean, se] = sampledExceedance(c, k.delta, k.inflation, 2'000'000, 7);
      EXPECT_EQ(j.status, JointExceedanceStatus::kConverged)
          << "coupling " << coupling << " delta " << k.delta;
      EXPECT_LE(j.relative_error, 1e-6) << "coupling " << coupling << " delta " << k.delta;
      EXPECT_LT(se, 0.05 * mean) << "the sample must be informative";
      EXPECT_NEAR(j.probability, mean, 4.0 * std::hypot(se, j.relative_error * j.probability))
          << "coupling " << coupling << " delta " << k.delta;
    }
  }
}

// Far into the tail (P near 5e-2, 2e-16 and 5e-17) the paper's coupled pairs reach the tolerance 1e-6, and
// the error they state holds: a run to 1e-4 agrees with the default run within the two stated errors.
TEST(JointExceedance, PaperPairsReachTheToleranceFarIntoTheTailAndStateTheirError) {
  JointExceedanceOptions loose;
  loose.relative_tolerance = 1e-4;
  for (const auto& [coupling, delta] : {std::pair{0.9, 8.5}, std::pair{0.5, 30.0}, std::pair{0.9, 32.0}}) {
    const Eigen::MatrixXd c = paperCovariance({0, 1}, coupling);
    const JointExceedance fine = jointErrorNormExceedance(c, delta);
    const JointExceedance coarse = jointErrorNormExceedance(c, delta, loose);
    EXPECT_EQ(fine.status, JointExceedanceStatus::kConverged)
        << "coupling " << coupling << " delta " << delta;
    EXPECT_LE(fine.relative_error, 1e-6);
    EXPECT_LE(coarse.relative_error, 1e-4);
    EXPECT_LT(fine.probability, delta > 20.0 ? 1e-15 : 1.0);
    EXPECT_NEAR(coarse.probability, fine.probability,
                coarse.relative_error * coarse.probability + fine.relative_error * fine.probability)
        << "coupling " << coupling << " delta " << delta;
  }
}

// The inversion is general in the number of blocks: for one block it equals the closed-form marginal,
// and for the paper's coupled pairs it agrees with the product rules, an independent method, within their
// stated error.
TEST(JointExceedance, TheInversionAgreesWithTheMarginalsAndWithTheProductRules) {
  const detail::InversionLevel level = detail::JointSurvivalInversion::levels()[2];
  auto inverted = [&](const Eigen::MatrixXd& c, double delta) {
    const auto inversion = detail::JointSurvivalInversion::make(c, delta);
    EXPECT_TRUE(inversion.has_value());
    const auto plan = inversion->plan(level);
    EXPECT_TRUE(plan.has_value());
    return inversion->integrate(*plan, level).value_or(-1.0);
  };
  for (double delta : {2.0, 8.5, 16.0, 32.0}) {
    const Eigen::MatrixXd one = paperCovariance({0}, 0.0);
    const double marginal = errorNormExceedance(
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(one.topLeftCorner<3, 3>()).eigenvalues(), delta);
    EXPECT_NEAR(inverted(one, delta) / marginal, 1.0, 1e-9) << "delta " << delta;
    for (double coupling : {0.5, 0.9}) {
      const Eigen::MatrixXd pair = paperCovariance({0, 1}, coupling);
      const JointExceedance rules = jointErrorNormExceedance(pair, delta);
      ASSERT_EQ(rules.method, JointExceedanceMethod::kProductRule);
      EXPECT_NEAR(inverted(pair, delta) / rules.probability, 1.0, rules.relative_error + 1e-8)
          << "coupling " << coupling << " delta " << delta;
    }
  }
}

// The paper's arms R1-R3 coupled, down to 6e-23: each triple states at most 1e-6, and a run to a looser 1e-4
// agrees with it within the two stated errors.
TEST(JointExceedance, PaperTriplesReachTheToleranceFarIntoTheTailAndStateTheirError) {
  JointExceedanceOptions loose;
  loose.relative_tolerance = 1e-4;
  for (const auto& [coupling, delta] : {std::pair{0.5, 16.0}, std::pair{0.5, 24.0}, std::pair{0.9, 32.0}}) {
    const Eigen::MatrixXd c = paperCovariance({0, 1, 2}, coupling);
    const JointExceedance fine = jointErrorNormExceedance(c, delta);
    const JointExceedance coarse = jointErrorNormExceedance(c, delta, loose);
    EXPECT_EQ(fine.method, JointExceedanceMethod::kLaplaceInversion);
    EXPECT_EQ(fine.status, JointExceedanceStatus::kConverged)
        << "coupling " << coupling << " delta " << delta;
    EXPECT_LE(fine.relative_error, 1e-6);
    EXPECT_LT(fine.probability, delta > 20.0 ? 1e-15 : 1e-7);
    EXPECT_NEAR(coarse.probability, fine.probability,
                coarse.relative_error * coarse.probability + fine.relative_error * fine.probability)
        << "coupling " << coupling << " delta " << delta;
  }
}

// One arm at two configurations (shared inputs), and a coupled triple.
TEST(JointExceedance, SharedInputsAndTriplesAgreeWithSamples) {
  const FirstOrderError a = movedArmError(0, false), b = movedArmError(0, true, 4, -0.4);
  const Eigen::MatrixXd same_arm = jointErrorCovariance({&a, &b}, {0, 0}, 0.0);
  const Eigen::MatrixXd triple = paperCovariance({0, 1, 2}, 0.5);
  for (const auto& [c, delta] :
       {std::pair{same_arm, 3.0}, std::pair{same_arm, 7.0}, std::pair{triple, 2.5}, std::pair{triple, 6.0}}) {
    const JointExceedance j = jointErrorNormExceedance(c, delta);
    const auto [mean, se] = sampledExceedance(c, delta, 1.0, 2'000'000, 11);
    // Pairs and triples reach the tolerance.
    EXPECT_LE(j.relative_error, 1e-6) << "delta " << delta;
    EXPECT_LT(se, 0.05 * mean);
    EXPECT_NEAR(j.probability, mean, 4.0 * std::hypot(se, j.relative_error * j.probability))
        << "delta " << delta;
  }
}

TEST(JointExceedance, BadInputIsAnErrorNamingIt) {
  auto message = [](const Eigen::MatrixXd& c, double delta, JointExceedanceOptions o = {}) -> std::string {
    try {
      jointErrorNormExceedance(c, delta, o);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  Eigen::MatrixXd nan = isotropicPair(0.5);
  nan(1, 1) = std::nan("");
  Eigen::MatrixXd indefinite = isotropicPair(0.5);
  indefinite(0, 3) = indefinite(3, 0) = 2.0;
  JointExceedanceOptions tolerance;
  tolerance.relative_tolerance = -1.0;
  EXPECT_NE(message(isotropicPair(0.5), 0.0).find("delta"), std::string::npos);
  EXPECT_NE(message(nan, 1.0).find("finite"), std::string::npos);
  EXPECT_NE(message(indefinite, 1.0).find("positive semi-definite"), std::string::npos);
  EXPECT_NE(message(Eigen::MatrixXd::Identity(4, 4), 1.0).find("3k x 3k"), std::string::npos);
  EXPECT_NE(message(isotropicPair(0.5), 1.0, tolerance).find("relative_tolerance"), std::string::npos);
  JointExceedanceOptions triple_budget;
  triple_budget.max_triple_evaluations = 10;
  EXPECT_NE(message(isotropicTriple(0.5), 1.0, triple_budget).find("max_triple_evaluations"),
            std::string::npos);
  Eigen::MatrixXd flat = isotropicPair(0.5);
  flat(2, 2) = 0.25;  // rank-deficient block with a correlation: still positive semi-definite
  flat.row(2).setZero();
  flat.col(2).setZero();
  EXPECT_NE(message(flat, 1.0).find("singular error covariance"), std::string::npos);
  // e_1 = e_2: one arm twice at one configuration. No joint density, and no isotropic split either.
  EXPECT_NE(message(isotropicPair(1.0), 3.0).find("exactly dependent"), std::string::npos);
}

TEST(ImpliedCorrelation, ReproducesThePairProbabilityThroughPhi2) {
  for (const auto& [bi, bj, rho] : {std::tuple{1.0, 2.0, 0.3}, std::tuple{-1.0, 0.5, 0.8},
                                    std::tuple{5.0, 5.5, 0.1}, std::tuple{3.0, 4.0, -0.4}}) {
    const double p = bivariateNormalCdf(-bi, -bj, rho);
    EXPECT_NEAR(impliedCorrelation(bi, bj, p), rho, 1e-9);
  }
  EXPECT_EQ(impliedCorrelation(1.0, 1.0, 0.5), 1.0);  // above Phi(-1): more than full dependence allows
  EXPECT_EQ(impliedCorrelation(1.0, 1.0, 0.0), -1.0);
  EXPECT_THROW(impliedCorrelation(1.0, 1.0, 1.5), InputError);
}

Scenario coupledScenario(const char* rho, double coupling) {
  nlohmann::json j = nlohmann::json::parse(defaultScenarioText());
  j["correlation"] = {{"rho", rho}, {"input_coupling", coupling}};
  return parseScenario(j.dump());
}

// rho: "implied" takes each pair's rho from the model's P_ij with the linear-exact indices.
TEST(FirstOrderModel, AnImpliedScenarioReproducesTheModelsPairsThroughEq28) {
  const Scenario s = coupledScenario("implied", 0.5);
  const SystemReliability r = analyzeSystemReliability(s, computeSystemGeometry(s));
  EXPECT_EQ(r.rho_source, CorrelationSpec::Kind::kImplied);
  const SystemAnalysis& series = *r.find(SystemKind::kSeries);
  for (const PairFailure& pair : series.pairs) {
    const FirstOrderModel& m = series.model;
    const int i = series.system.positionOf(pair.first), j = series.system.positionOf(pair.second);
    EXPECT_EQ(pair.rho, m.implied_rho(i, j));
    EXPECT_GT(pair.rho, 0.0);
    EXPECT_NEAR(bivariateNormalCdf(-series.component(pair.first)->reliability.linear_exact.beta,
                                   -series.component(pair.second)->reliability.linear_exact.beta, pair.rho),
                m.probabilities.pf_pair(i, j), 1e-9);
  }
}

// The m = 3 check: the model's lp3 of the series system (exact for three components given the
// triple) against a direct sample of the linearized system (Gaussian e of the three arms, coupled).
TEST(FirstOrderModel, Lp3OfThreeCoupledArmsEqualsASampleOfTheLinearizedSystem) {
  const Scenario s = coupledScenario("derived", 0.5);
  const SystemReliability r = analyzeSystemReliability(s, computeSystemGeometry(s));
  const FirstOrderModel& m = r.find(SystemKind::kSeries)->model;
  ASSERT_TRUE(m.triples.has_value()) << m.note;
  const NamedInterval* lp3 = nullptr;
  for (const NamedInterval& n : m.methods) lp3 = n.method == BoundMethod::kLp3 ? &n : lp3;
  ASSERT_NE(lp3, nullptr);
  EXPECT_NEAR(lp3->interval.lower, lp3->interval.upper, 1e-9);
  // P(any |e_b| > delta) = 1 - P(every |e_b| <= delta), sampled.
  const Eigen::MatrixXd sigma = paperCovariance({0, 1, 2}, 0.5);
  const Eigen::MatrixXd root = Eigen::LLT<Eigen::MatrixXd>(sigma).matrixL();
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  const long n = 2'000'000;
  long failures = 0;
  Eigen::VectorXd z(9);
  for (long i = 0; i < n; ++i) {
    for (int d = 0; d < 9; ++d) z[d] = normal(rng);
    const Eigen::VectorXd e = root * z;
    failures += (e.segment<3>(0).norm() > s.delta || e.segment<3>(3).norm() > s.delta ||
                 e.segment<3>(6).norm() > s.delta)
                    ? 1
                    : 0;
  }
  const double p = static_cast<double>(failures) / n, se = std::sqrt(p * (1 - p) / n);
  // lp3 = sum P_i - sum P_ij + P_123: the stated errors of the pairs and the triple enter too.
  double stated = m.triple_relative_error * m.triples->values[0];
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j) stated += m.pair_relative_error(i, j) * m.probabilities.pf_pair(i, j);
  EXPECT_NEAR(lp3->interval.lower, p, 4.0 * std::hypot(se, stated)) << "se " << se << " stated " << stated;
  // The comparison is informative: the allowance is under 1 % of the probability (the sample's standard
  // error, 1.6e-4 of it, dominates; the pairs and the triple state about 1e-7).
  EXPECT_LT(4.0 * std::hypot(se, stated), 0.01 * p);
}

// The pairs, the triples and the two systems are computed concurrently, each into its own slot: one
// thread and every thread give the same bits.
TEST(FirstOrderModel, TheModelIsTheSameOnOneThreadAsOnAll) {
  const Scenario s = coupledScenario("derived", 0.5);
  const SystemGeometry g = computeSystemGeometry(s);
  AnalysisOptions small;
  small.model.max_evaluations = 4000;
  const SystemReliability all = analyzeSystemReliability(s, g, small);
  const SystemReliability one = [&] {
    const tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
    return analyzeSystemReliability(s, g, small);
  }();
  ASSERT_TRUE(all.find(SystemKind::kParallel) != nullptr && one.find(SystemKind::kParallel) != nullptr);
  // The series system has three components (three pairs and a triple), the parallel one two followers.
  ASSERT_TRUE(all.find(SystemKind::kSeries)->model.triples.has_value() &&
              one.find(SystemKind::kSeries)->model.triples.has_value());
  EXPECT_EQ(all.find(SystemKind::kSeries)->model.triples->values,
            one.find(SystemKind::kSeries)->model.triples->values);
  for (const auto& [a, b] :
       {std::pair{&all.find(SystemKind::kSeries)->model, &one.find(SystemKind::kSeries)->model},
        std::pair{&all.find(SystemKind::kParallel)->model, &one.find(SystemKind::kParallel)->model}}) {
    EXPECT_GT(a->probabilities.pf_pair(0, 1), a->probabilities.pf[0] * a->probabilities.pf[1]);
    EXPECT_EQ(a->probabilities.pf_pair, b->probabilities.pf_pair);
    EXPECT_EQ(a->pair_relative_error, b->pair_relative_error);
    EXPECT_EQ(a->absolute_error, b->absolute_error);
  }
}

// The model's budget is the caller's (AnalysisOptions): a smaller one is honoured, and states a larger
// error; an unusable one is refused with the option's name and value.
TEST(FirstOrderModel, TheAnalysisOptionsSetTheModelsBudget) {
  const Scenario s = coupledScenario("derived", 0.5);
  const SystemGeometry g = computeSystemGeometry(s);
  AnalysisOptions small;
  small.model.max_evaluations = 1000;
  small.model.max_triple_evaluations = 1000;
  small.model.qmc_points = 4096;
  AnalysisOptions larger = small;
  larger.model.max_evaluations = 200'000;
  const SystemReliability coarse = analyzeSystemReliability(s, g, small);
  const SystemReliability fine = analyzeSystemReliability(s, g, larger);
  const Eigen::MatrixXd& e_coarse = coarse.find(SystemKind::kSeries)->model.pair_relative_error;
  const Eigen::MatrixXd& e_fine = fine.find(SystemKind::kSeries)->model.pair_relative_error;
  EXPECT_GT(e_coarse(0, 1), 3.0 * e_fine(0, 1));
  const double p_coarse = coarse.find(SystemKind::kSeries)->model.probabilities.pf_pair(0, 1);
  const double p_fine = fine.find(SystemKind::kSeries)->model.probabilities.pf_pair(0, 1);
  EXPECT_NEAR(p_coarse, p_fine, 4.0 * (e_coarse(0, 1) * p_coarse + e_fine(0, 1) * p_fine));
  AnalysisOptions bad;
  bad.model.max_evaluations = 10;
  try {
    analyzeSystemReliability(s, g, bad);
    ADD_FAILURE() << "a budget of 10 was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("model.max_evaluations"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("10"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mmrel
