#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/SVD>

#include <nlohmann/json.hpp>
#include "mmrel/core/base/error.hpp"
#include "mmrel/core/first_order/arm_reliability.hpp"
#include "mmrel/core/form/arm_limit_state.hpp"
#include "mmrel/core/model/scenario.hpp"
#include "mmrel/mc/estimators/estimate.hpp"
#include "mmrel/mc/io/report_json.hpp"
#include "mmrel/mc/validation/default_scenario.hpp"
#include "test_support.hpp"

namespace mmrel {
namespace {

using test::expectInputError;
using test::relativeError;

struct PaperArm {
  std::string name;
  RobotSpec robot;
  Eigen::VectorXd q;
  double delta;
};

// The paper's six-axis robot and arm `name` (Section 4), with the clearance sigma scaled by `scale`
// (0.1: 0.05 degrees instead of the paper's 0.5).
PaperArm paperArm(const std::string& name, double scale) {
  const Scenario scenario = defaultScenario();
  const ArmSpec& arm = scenario.arms.at(static_cast<std::size_t>(scenario.armIndex(name)));
  PaperArm p{name, scenario.robotOf(arm), arm.q, scenario.delta};
  p.robot.random.sigma_clearance *= scale;
  return p;
}

TEST(ArmLimitState, ActiveInputsAndDeviations) {
  const PaperArm arm = paperArm("R1", 0.1);
  const ArmLimitState ls(arm.robot.model(), arm.robot.random, arm.q, arm.delta);
  // sigma a = [0.04, 0.32, 0.07, 0, 0, 0], d = [0.33, 0, 0, 0.31, 0, 0.07], every clearance > 0.
  const std::vector<int> expected = {0, 1, 2, 6, 9, 11, 12, 13, 14, 15, 16, 17};
  EXPECT_EQ(ls.activeInputs(), expected);
  ASSERT_EQ(ls.dimension(), 12);
  EXPECT_DOUBLE_EQ(ls.activeSigma()[1], 0.32);
  EXPECT_DOUBLE_EQ(ls.activeSigma()[4], 0.31);
  EXPECT_NEAR(ls.activeSigma()[6], 0.05 * kPi / 180, 1e-17);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(12);
  u[4] = 2.0;    // d_4
  u[11] = -1.0;  // zeta_6
  const ArmDeviation dev = ls.deviation(u);
  EXPECT_DOUBLE_EQ(dev.delta_d[3], 0.62);
  EXPECT_DOUBLE_EQ(dev.clearance[5], -0.05 * kPi / 180);
  EXPECT_EQ(dev.delta_a.cwiseAbs().sum() + dev.delta_d.cwiseAbs().sum(), 0.62);

  ArmData data(ls.model());
  EXPECT_EQ(ls.value(Eigen::VectorXd::Zero(12), data), arm.delta);  // no deviation, no error
  EXPECT_LT((ls.nominalPosition() - toolPose(ls.model(), arm.q).translation()).norm(), 1e-12);
}

TEST(ArmLimitState, GradientMatchesCentralDifferences) {
  for (double scale : {0.1, 1.0}) {
    const PaperArm arm = paperArm("R1", scale);
    const ArmLimitState ls(arm.robot.model(), arm.robot.random, arm.q, arm.delta);
    ArmData data(ls.model());
    std::mt19937_64 rng(5);
    std::normal_distribution<double> z;
    for (int trial = 0; trial < 5; ++trial) {
      Eigen::VectorXd u(ls.dimension());
      for (int i = 0; i < u.size(); ++i) u[i] = 1.5 * z(rng);
      const Eigen::VectorXd analytic = ls.gradient(u, data);
      Eigen::VectorXd numeric(u.size());
      const double h = 1e-5;
      for (int i = 0; i < u.size(); ++i) {
        Eigen::VectorXd up = u, down = u;
        up[i] += h;
        down[i] -= h;
        numeric[i] = (ls.value(up, data) - ls.value(down, data)) / (2 * h);
      }
      EXPECT_LT((analytic - numeric).norm() / analytic.norm(), 1e-6)
          << "scale " << scale << " trial " << trial;
    }
    // At u = 0 (e = 0, not differentiable): the steepest direction, of slope s_1.
    const FirstOrderError first = firstOrderError(ls.model(), arm.robot.random, arm.q);
    const double s1 =
        Eigen::JacobiSVD<Eigen::MatrixXd>(Eigen::MatrixXd(first.scaled_jacobian)).singularValues()[0];
    EXPECT_NEAR(ls.gradient(Eigen::VectorXd::Zero(ls.dimension()), data).norm(), s1, 1e-12 * s1);
  }
}

TEST(ArmLimitState, SmallDeviationsFollowTheFirstOrderModel) {
  const PaperArm arm = paperArm("R2", 1.0);
  const ArmLimitState ls(arm.robot.model(), arm.robot.random, arm.q, arm.delta);
  const FirstOrderError first = firstOrderError(ls.model(), arm.robot.random, arm.q);
  ArmData data(ls.model());
  Eigen::VectorXd u(ls.dimension()), x = Eigen::VectorXd::Zero(18);
  for (int i = 0; i < u.size(); ++i) u[i] = 1e-4 * std::cos(1.0 + i);
  for (int i = 0; i < u.size(); ++i) x[ls.activeInputs()[static_cast<std::size_t>(i)]] = u[i];
  const Eigen::Vector3d linear = first.scaled_jacobian * x;
  // The error is linear in u up to O(|u|^2) terms: relative difference ~1e-4 here.
  EXPECT_LT((ls.positionError(u, data) - linear).norm() / linear.norm(), 1e-3);
}

TEST(ArmLimitState, InvalidInputsNameTheField) {
  const PaperArm arm = paperArm("R1", 1.0);
  const ArmModel model = arm.robot.model();
  for (double bad : {0.0, -2.5, test::kNan, test::kInf}) {
    expectInputError([&] { ArmLimitState(model, arm.robot.random, arm.q, bad); },
                     {"delta", formatValue(bad)});
    expectInputError([&] { analyzeArmForm(model, arm.robot.random, arm.q, bad); },
                     {"delta", formatValue(bad)});
  }
  expectInputError([&] { analyzeArmForm(model, arm.robot.random, Eigen::VectorXd::Zero(5), 2.5); },
                   {"q", "6", "5"});
  Eigen::VectorXd q_nan = arm.q;
  q_nan[2] = test::kNan;
  expectInputError([&] { ArmLimitState(model, arm.robot.random, q_nan, 2.5); }, {"q[2]", "nan"});
  RandomModel none = arm.robot.random;
  none.sigma_a.setZero();
  none.sigma_d.setZero();
  none.sigma_clearance.setZero();
  expectInputError([&] { ArmLimitState(model, none, arm.q, 2.5); }, {"random", "standard deviation"});
  const ArmLimitState ls(model, arm.robot.random, arm.q, 2.5);
  ArmData data(model);
  expectInputError([&] { ls.value(Eigen::VectorXd::Zero(3), data); }, {"u", "12", "3"});
  FormOptions options;
  options.max_iterations = 0;
  expectInputError([&] { analyzeArmForm(model, arm.robot.random, arm.q, 2.5, options); },
                   {"max_iterations", "0"});
}

TEST(ArmForm, SmallClearanceR1) {
  const PaperArm arm = paperArm("R1", 0.1);
  const ArmModel model = arm.robot.model();
  const ArmFormAnalysis a = analyzeArmForm(model, arm.robot.random, arm.q, arm.delta);
  EXPECT_EQ(a.starts.size(), 6u);  // +-(delta / s_k) v_k, k = 1..3
  const FormResult& r = a.form;
  ASSERT_GE(r.design_points.size(), 2u);
  const DesignPoint& first = r.design_points[0];
  const DesignPoint& second = r.design_points[1];
  // Mirror images: u_2 ~ -u_1 and beta_2 ~ beta_1 (the second-order terms break the symmetry slightly).
  EXPECT_LT((first.u + second.u).norm(), 0.05 * first.beta);
  EXPECT_LT(relativeError(second.beta, first.beta), 0.03);
  // First order: beta = delta / s_1 (linear model).
  EXPECT_LT(relativeError(first.beta, arm.delta / a.singular_values[0]), 0.03);
  EXPECT_LT(r.pf_single, r.pf_multi);
  EXPECT_LE(r.pf_multi, 2.2 * r.pf_single);
  EXPECT_FALSE(r.multi_is_upper_bound);

  // The limit surface is nearly the elliptic cylinder |J diag(sigma) u| = delta, whose curvatures at
  // the design point are -s_k^2 / (s_1 delta), k = 2, 3, and 0 along the other 9 directions.
  const Eigen::VectorXd& s = a.singular_values;
  for (const DesignPoint* dp : {&first, &second}) {
    ASSERT_EQ(dp->sorm.curvatures.size(), 11);
    EXPECT_LT(relativeError(dp->sorm.curvatures[0], -s[1] * s[1] / (s[0] * arm.delta)), 0.03);
    EXPECT_LT(relativeError(dp->sorm.curvatures[1], -s[2] * s[2] / (s[0] * arm.delta)), 0.03);
    EXPECT_LT(dp->sorm.curvatures.tail(9).cwiseAbs().maxCoeff(), 0.01);
    EXPECT_TRUE(dp->local_minimum);
    EXPECT_TRUE(dp->sorm.valid) << dp->sorm.note;
  }

  // Against P(|e| > delta) of the linear model: the cylinder curves around the origin (negative
  // curvatures), so two half-spaces miss a part of the failure domain; with the curvatures the
  // multi-point SORM matches it. (Pf of the exact limit state differs from the linear one by the small
  // second-order terms of the clearances.)
  const double linear_exact =
      analyzeArmReliability(model, arm.robot.random, arm.q, arm.delta).linear_exact.pf;
  EXPECT_GT(r.pf_multi, 0.5 * linear_exact);
  EXPECT_LT(r.pf_multi, linear_exact);
  EXPECT_LT(relativeError(r.sorm_multi_breitung, linear_exact), 0.05);
  EXPECT_LT(relativeError(r.sorm_multi_hohenbichler, linear_exact), 0.05);
  EXPECT_LT(relativeError(r.sorm_multi_tvedt, linear_exact), 0.05);
}

std::string formatRow(double v) {
  std::ostringstream out;
  out << std::setprecision(5) << v;
  return out.str();
}

TEST(ArmForm, ReportPaperArms) {
  std::cout
      << "arm  clearance_deg  betas  pf_single  pf_multi  breitung  hohenbichler  tvedt  linear_exact\n";
  for (double scale : {0.1, 1.0}) {
    for (const std::string name : {"R1", "R2", "R3"}) {
      const PaperArm arm = paperArm(name, scale);
      const ArmModel model = arm.robot.model();
      const ArmFormAnalysis a = analyzeArmForm(model, arm.robot.random, arm.q, arm.delta);
      const double linear_exact =
          analyzeArmReliability(model, arm.robot.random, arm.q, arm.delta).linear_exact.pf;
      const FormResult& r = a.form;
      ASSERT_GE(r.design_points.size(), 2u) << name << " " << scale;
      std::string betas;
      for (const DesignPoint& dp : r.design_points) {
        if (!betas.empty()) betas.append("/");
        betas.append(formatRow(dp.beta));
      }
      const std::string row = name + " " + formatRow(0.5 * scale) + " " + betas + " " +
                              formatRow(r.pf_single) + " " + formatRow(r.pf_multi) + " " +
                              formatRow(r.sorm_multi_breitung) + " " + formatRow(r.sorm_multi_hohenbichler) +
                              " " + formatRow(r.sorm_multi_tvedt) + " " + formatRow(linear_exact);
      std::cout << row << "\n";
      for (const DesignPoint& dp : r.design_points) {
        if (!dp.sorm.note.empty())
          std::cout << "    beta " << formatRow(dp.beta) << ": " << dp.sorm.note << "\n";
      }
      RecordProperty(name + "_clearance_" + formatRow(0.5 * scale), row);
      EXPECT_LT(r.pf_single, r.pf_multi);
    }
  }
}

// Regressions of the hostile-input findings (issue "Hardening"): each failed, crashed or hung
// before its fix.
using nlohmann::json;

// A FORM analysis without a design point says why (the JSON had null values and no note).
TEST(ArmForm, FormWithoutADesignPointSaysWhy) {
  const Scenario s = defaultScenario();
  const RobotSpec& robot = s.robotOf(s.arms[0]);
  const ArmModel model = robot.model();
  for (const auto& [delta, reason] : std::vector<std::pair<double, std::string>>{
           {1e155, "Phi(-|u|) underflows: Pf is 0"}, {1e-300, "delta is far below the error's spread"}}) {
    const ArmFormAnalysis a = analyzeArmForm(model, robot.random, s.arms[0].q, delta);
    ASSERT_TRUE(a.form.design_points.empty()) << delta;
    EXPECT_TRUE(std::isnan(a.form.pf_single));
    EXPECT_NE(a.form.note.find("no search converged"), std::string::npos) << a.form.note;
    EXPECT_NE(a.form.note.find(reason), std::string::npos) << a.form.note;
    const json form = json::parse(mc::toJson(a.form));
    EXPECT_EQ(form["note"], a.form.note);
  }
}

// The default scenario's multi-point Breitung value of R1 is 1.24: flagged, and no verdict against it.
TEST(ArmForm, SormValuesOutsideTheUnitIntervalAreFlagged) {
  const Scenario s = defaultScenario();
  const RobotSpec& robot = s.robotOf(s.arms[0]);
  const ArmModel model = robot.model();
  const FormResult form = analyzeArmForm(model, robot.random, s.arms[0].q, s.delta).form;
  ASSERT_GT(form.sorm_multi_breitung, 1.0);
  EXPECT_EQ(form.sormOutsideUnitInterval(), std::vector<std::string>{"breitung"});
  EXPECT_NE(form.note.find("multi-point SORM outside [0, 1] (breitung)"), std::string::npos) << form.note;
  const json j = json::parse(mc::toJson(form));
  EXPECT_EQ(j["sorm_outside_unit_interval"], json::array({"breitung"}));
  mc::Estimate e = mc::crudeEstimate(900, 1000, 0.95);
  EXPECT_EQ(mc::verdictOf(e, {1.24, 1.24}), mc::Verdict::kUndecided);
  EXPECT_EQ(mc::verdictOf(e, {0.9, 0.9}), mc::Verdict::kInside);
}

}  // namespace
}  // namespace mmrel
