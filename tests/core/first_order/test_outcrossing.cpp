// Rice's outcrossing rate of the first-order error (core/outcrossing.hpp) against closed forms, and its
// first-passage estimate against a sample of the linearized model along a path.
#include <cmath>
#include <cstdint>
#include <random>

#include <gtest/gtest.h>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/first_order/arm_reliability.hpp"
#include "mmrel/core/first_order/outcrossing.hpp"
#include "paper_fixture.hpp"

namespace mmrel {
namespace {

const RobotSpec& paperRobot() {
  const Scenario& s = test::paperScenario();
  return s.robots.at(s.arms[0].robot);
}

FirstOrderError paperError(const Eigen::VectorXd& q) {
  return firstOrderError(paperRobot().model(), paperRobot().random, q);
}

Eigen::Matrix3d skewZ() {
  Eigen::Matrix3d z;
  z << 0, -1, 0, 1, 0, 0, 0, 0, 0;
  return z;
}

// e(t) = s(t) e_0 with s growing at rate a: no sample ever crosses back, so nu = dP/dt = a delta
// f_|e|(delta), the density of |e| at delta (by central differences of the linear-exact Pf).
TEST(Outcrossing, AGrowingErrorCrossesOutAtTheRateItsPfGrows) {
  const FirstOrderError e = paperError(test::paperScenario().arms[0].q);
  for (double delta : {3.0, 8.0, 16.0}) {
    const double a = 0.7, h = 1e-4 * delta;
    const double density =
        (errorNormExceedance(e.eigenvalues, delta - h) - errorNormExceedance(e.eigenvalues, delta + h)) /
        (2.0 * h);
    const double nu = ballOutcrossingRate(e.covariance, a * e.covariance, a * a * e.covariance, delta);
    EXPECT_NEAR(nu / (a * delta * density), 1.0, 1e-6) << "delta " << delta;
  }
}

// e(t) = R_z(omega t) e_0 turns without changing |e|: nothing crosses out.
TEST(Outcrossing, ATurningErrorNeverCrossesOut) {
  const FirstOrderError e = paperError(test::paperScenario().arms[0].q);
  const double omega = 0.3;
  const Eigen::Matrix3d k = omega * skewZ() * e.covariance;
  const Eigen::Matrix3d v = omega * omega * skewZ() * e.covariance * skewZ().transpose();
  const double scale = ballOutcrossingRate(e.covariance, Eigen::Matrix3d::Zero(), v, 6.0);
  EXPECT_GT(scale, 0.0);  // the same velocity, but independent of e, does cross out
  // sqrt(n'(V - K C^-1 K')n) carries the rounding of a difference: 1e-8 relative.
  EXPECT_LT(ballOutcrossingRate(e.covariance, k, v, 6.0), 1e-7 * scale);
}

// Along a path of the paper's arm (joints 2, 3 and 5 swing), P(t_0) + int nu dt against the first
// passage of a sample of the linearized model, e_k = S_k u at 401 steps, within 4 standard errors: in
// the tail (P about 4e-3) a sample that crosses out rarely crosses back in and out again, and the grid
// is fine enough that the discrete first passage is the continuous one.
TEST(Outcrossing, ThePathEstimateAgreesWithASampleOfTheLinearizedModel) {
  const Eigen::VectorXd q0 = test::paperScenario().arms[0].q;
  const int steps = 401;
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> s, velocity;
  std::vector<double> t;
  auto path = [&](double tk) {
    Eigen::VectorXd q = q0;
    q[1] += degToRad(25.0) * std::sin(0.9 * tk);
    q[2] -= degToRad(30.0) * std::sin(0.6 * tk);
    q[4] += degToRad(40.0) * std::sin(1.3 * tk);
    return q;
  };
  for (int k = 0; k < steps; ++k) {
    const double tk = 4.0 * k / (steps - 1.0), h = 1e-6;
    s.push_back(paperError(path(tk)).scaled_jacobian);
    velocity.push_back((paperError(path(tk + h)).scaled_jacobian - paperError(path(tk - h)).scaled_jacobian) /
                       (2.0 * h));
    t.push_back(tk);
  }
  const double delta = 12.0;
  const double p0 = errorNormExceedance(paperError(q0).eigenvalues, delta);
  const Outcrossing o = pathOutcrossing(s, velocity, t, delta, p0, ClearanceInTime::kFixed);
  ASSERT_TRUE(o.applies) << o.reason;
  EXPECT_GT(o.integrated_rate, 0.2 * p0);  // the path matters
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  const long samples = 400'000;
  long fails = 0;
  Eigen::VectorXd u(s[0].cols());
  for (long i = 0; i < samples; ++i) {
    for (Eigen::Index d = 0; d < u.size(); ++d) u[d] = normal(rng);
    bool failed = false;
    for (int k = 0; k < steps && !failed; ++k) failed = (s[static_cast<std::size_t>(k)] * u).norm() > delta;
    fails += failed;
  }
  const double p = static_cast<double>(fails) / samples, se = std::sqrt(p * (1.0 - p) / samples);
  EXPECT_NEAR(o.pf, p, 4.0 * se) << "outcrossing " << o.pf << " sampled " << p << " +- " << se;
}

TEST(Outcrossing, ItDoesNotApplyToClearancesThatChangeOrASingularError) {
  const FirstOrderError e = paperError(test::paperScenario().arms[0].q);
  const std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> s = {e.scaled_jacobian, e.scaled_jacobian};
  const std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> still_velocity(2, 0.0 * e.scaled_jacobian);
  const Outcrossing fresh =
      pathOutcrossing(s, still_velocity, {0.0, 1.0}, 5.0, 0.1, ClearanceInTime::kIndependent);
  EXPECT_FALSE(fresh.applies);
  EXPECT_NE(fresh.reason.find("not differentiable"), std::string::npos);
  const Outcrossing still = pathOutcrossing(s, still_velocity, {0.0, 1.0}, 5.0, 0.1, ClearanceInTime::kFixed);
  ASSERT_TRUE(still.applies);
  EXPECT_EQ(still.pf, 0.1);  // standing still, nothing crosses out
  Eigen::Matrix<double, 3, Eigen::Dynamic> flat = e.scaled_jacobian;
  flat.row(2).setZero();
  const Outcrossing singular =
      pathOutcrossing({flat, flat}, still_velocity, {0.0, 1.0}, 5.0, 0.1, ClearanceInTime::kFixed);
  EXPECT_FALSE(singular.applies);
  EXPECT_NE(singular.reason.find("singular at t = 0"), std::string::npos);
  EXPECT_THROW(ballOutcrossingRate(e.covariance, e.covariance, e.covariance, -1.0), InputError);
}

}  // namespace
}  // namespace mmrel
