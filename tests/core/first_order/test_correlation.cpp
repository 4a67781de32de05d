#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "mmrel/core/analysis/system_reliability.hpp"
#include "mmrel/core/base/error.hpp"
#include "mmrel/core/first_order/correlation.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/io/scenario.hpp"
#include "mmrel/mc/validation/default_scenario.hpp"

namespace mmrel {
namespace {

FirstOrderError fromScaledJacobian(const Eigen::Matrix<double, 3, Eigen::Dynamic>& a) {
  FirstOrderError e;
  e.scaled_jacobian = a;
  e.jacobian = a;
  e.covariance = a * a.transpose();
  e.eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(e.covariance).eigenvalues().cwiseMax(0.0);
  return e;
}

TEST(DerivedCorrelation, ZeroCouplingIsZero) {
  const FirstOrderError a = fromScaledJacobian(Eigen::Matrix<double, 3, 4>::Random());
  EXPECT_EQ(derivedCorrelation(a, a, 0.0), 0.0);
  EXPECT_THROW(derivedCorrelation(a, a, 1.0), InputError);
  EXPECT_THROW(derivedCorrelation(a, a, -0.2), InputError);
}

// Rank-one errors: e_i = X e_x, e_j = Y e_x with corr(X, Y) = c, and
// corr(|X|, |Y|) = ((2/pi)(sqrt(1 - c^2) + c asin c) - 2/pi) / (1 - 2/pi).
TEST(DerivedCorrelation, ClosedFormForRankOneErrors) {
  Eigen::Matrix<double, 3, 3> a = Eigen::Matrix<double, 3, 3>::Zero();
  a(0, 1) = 0.7;
  Eigen::Matrix<double, 3, 3> b = Eigen::Matrix<double, 3, 3>::Zero();
  b(2, 1) = 1.9;  // a different direction and scale: the norms do not care
  for (double c : {0.1, 0.5, 0.8, 0.95}) {
    const double expected =
        ((2 / M_PI) * (std::sqrt(1 - c * c) + c * std::asin(c)) - 2 / M_PI) / (1 - 2 / M_PI);
    EXPECT_NEAR(derivedCorrelation(fromScaledJacobian(a), fromScaledJacobian(b), c), expected, 1e-3) << c;
  }
}

// The quasi-Monte Carlo rule treats its two blocks differently; the correlation of a pair must not
// depend on the order they are given in (issue 33: the orders differed by about 1e-4).
TEST(DerivedCorrelation, IsExactlySymmetric) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> z;
  Eigen::Matrix<double, 3, 6> a, b;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 6; ++k) {
      a(i, k) = z(rng);
      b(i, k) = z(rng);
    }
  const FirstOrderError ea = fromScaledJacobian(a), eb = fromScaledJacobian(b);
  for (double c : {0.3, 0.9}) EXPECT_EQ(derivedCorrelation(ea, eb, c), derivedCorrelation(eb, ea, c)) << c;
  EXPECT_EQ(sameArmCorrelation(ea, eb), sameArmCorrelation(eb, ea));
}

TEST(DerivedCorrelation, MatchesFixedSeedMonteCarlo) {
  std::mt19937_64 rng(31);
  std::normal_distribution<double> z;
  Eigen::Matrix<double, 3, 6> a, b;
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 6; ++k) {
      a(i, k) = z(rng);
      b(i, k) = z(rng);
    }
  }
  const double c = 0.6;
  const double derived = derivedCorrelation(fromScaledJacobian(a), fromScaledJacobian(b), c);
  // The common-cause model sampled directly: u_ik = sqrt(c) Z_k + sqrt(1 - c) Z_ik.
  const int n = 1'000'000;
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  Eigen::Matrix<double, 6, 1> common, own_a, own_b;
  for (int s = 0; s < n; ++s) {
    for (int k = 0; k < 6; ++k) {
      common[k] = z(rng);
      own_a[k] = z(rng);
      own_b[k] = z(rng);
    }
    const double x = (a * (std::sqrt(c) * common + std::sqrt(1 - c) * own_a)).norm();
    const double y = (b * (std::sqrt(c) * common + std::sqrt(1 - c) * own_b)).norm();
    sx += x;
    sy += y;
    sxx += x * x;
    syy += y * y;
    sxy += x * y;
  }
  const double r =
      (sxy / n - sx / n * sy / n) / std::sqrt((sxx / n - sx / n * sx / n) * (syy / n - sy / n * sy / n));
  const double se = (1 - r * r) / std::sqrt(n);  // large-sample standard error of a correlation
  EXPECT_NEAR(derived, r, 4 * se);
  EXPECT_GT(derived, 0.05);
}

TEST(DerivedCorrelation, ADerivedScenarioTakesEachPairsRhoFromItsTwoArms) {
  // rho: "derived" replaces the paper's one assumed rho by each pair's first-order correlation of g,
  // in the series system (desired configurations) and in the parallel one (the followers' IK ones).
  nlohmann::json j = nlohmann::json::parse(defaultScenarioText());
  j["correlation"] = {{"rho", "derived"}, {"input_coupling", 0.5}};
  const Scenario scenario = parseScenario(j.dump());
  const SystemReliability r = analyzeSystemReliability(scenario, computeSystemGeometry(scenario));
  EXPECT_EQ(r.rho_source, CorrelationSpec::Kind::kDerived);
  ASSERT_NE(r.find(SystemKind::kParallel), nullptr);
  for (const SystemAnalysis* system : {r.find(SystemKind::kSeries), r.find(SystemKind::kParallel)}) {
    ASSERT_FALSE(system->pairs.empty());
    for (const PairFailure& pair : system->pairs) {
      const int i = system->system.positionOf(pair.first), j = system->system.positionOf(pair.second);
      // The quasi-Monte Carlo rule's stated accuracy (1e-3): it is not exactly symmetric in its arguments.
      const double rho = derivedCorrelation(system->component(pair.first)->reliability.error,
                                            system->component(pair.second)->reliability.error, 0.5);
      EXPECT_NEAR(system->rho(i, j), rho, 1e-3);
      EXPECT_EQ(system->rho(j, i), system->rho(i, j));
      EXPECT_EQ(pair.rho, system->rho(i, j));
      EXPECT_GT(rho, 0.05);
      EXPECT_LT(rho, 0.5);  // at most the coupling: the arms share only that part of their inputs
    }
  }
}

}  // namespace
}  // namespace mmrel
