// The cell's first-order model (core/cell/cell_first_order.hpp): its covariance against a large
// fixed-seed sample of the exact cell at small sigmas, within 4 standard errors per entry; the leader's
// clearance columns against their closed form through the contact's lever; shares that add up; the
// follower and pair probabilities of the Gaussian model.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cell_fixture.hpp"
#include "mmrel/core/cell/cell_first_order.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/io/scenario.hpp"
#include "mmrel/core/kinematics/pose.hpp"

namespace mmrel {
namespace {

using Cell = test::CellOf;

// Each entry of a sample covariance of n Gaussian draws against the model's, within 4 standard errors:
// se(C_ab) = sqrt((C_aa C_bb + C_ab^2) / n).
void expectCovarianceWithin4Se(const Eigen::MatrixXd& sampled, const Eigen::MatrixXd& c, int n,
                               const std::string& what) {
  ASSERT_EQ(sampled.rows(), c.rows());
  for (Eigen::Index a = 0; a < c.rows(); ++a)
    for (Eigen::Index b = a; b < c.cols(); ++b) {
      const double se = std::sqrt((c(a, a) * c(b, b) + c(a, b) * c(a, b)) / n);
      EXPECT_LE(std::abs(sampled(a, b) - c(a, b)), 4.0 * se)
          << what << " entry " << a << ", " << b << ": sampled " << sampled(a, b) << ", model " << c(a, b);
    }
}

// At sigmas scaled by 1e-2 the cell is linear to about 1e-2 of its spread: the sample covariance of
// m / 1e-2 over 20,000 samples matches J J' entry by entry within 4 standard errors, and so does each
// calibration's estimated pose (its deviation from the true transform's, over 1e-2).
TEST(CellFirstOrder, TheCovarianceIsTheSampledCellsAtSmallSigmas) {
  Cell cell(test::cellScenarioJson());
  const CellFirstOrderModel first = cellFirstOrderModel(cell.model, cell.scenario.delta);
  const std::size_t inputs = cell.model.inputs().size();
  constexpr double kScale = 1e-2;
  constexpr int kSamples = 20000;
  CellWorkspace workspace(cell.model);
  CellOutcome outcome;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  std::vector<double> z(inputs);
  const std::size_t calibrations = cell.scenario.calibration.size();
  ASSERT_EQ(first.transform_covariance.size(), calibrations);
  std::vector<Pose6> nominal(calibrations);
  for (std::size_t c = 0; c < calibrations; ++c)
    nominal[c] = poseFromTransform(cell.model.trueTransform(static_cast<int>(c)));
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(6, 6);
  std::vector<Eigen::MatrixXd> transform_sum(calibrations, Eigen::MatrixXd::Zero(6, 6));
  for (int s = 0; s < kSamples; ++s) {
    for (double& v : z) v = kScale * normal(rng);
    evaluateCell(cell.model, z, workspace, outcome);
    Eigen::Matrix<double, 6, 1> m;
    m << outcome.mismatch[0] / kScale, outcome.mismatch[1] / kScale;
    sum += m * m.transpose();
    for (std::size_t c = 0; c < calibrations; ++c) {
      const Pose6 pose = poseFromTransform(workspace.estimated[c]);
      Eigen::Matrix<double, 6, 1> d;
      for (int k = 0; k < 6; ++k) {
        const double deviation = pose[k] - nominal[c][k];
        d[k] = (k < 3 ? deviation : std::remainder(deviation, 360.0)) / kScale;  // degrees across +-180
      }
      transform_sum[c] += d * d.transpose();
    }
  }
  expectCovarianceWithin4Se(sum / kSamples, first.covariance, kSamples, "mismatch");  // mean 0 to first order
  for (std::size_t c = 0; c < calibrations; ++c)
    expectCovarianceWithin4Se(transform_sum[c] / kSamples, first.transform_covariance[c], kSamples,
                              "calibration " + std::to_string(c));
}

// A calibration given as a pose with pose_sigma is that pose plus independent normals on its six
// parameters: its estimate's covariance is diag(pose_sigma^2) in mm and degrees, exactly.
TEST(CellFirstOrder, APoseSigmaIsTheCalibrationsCovariance) {
  nlohmann::json j = test::withExactCalibrations(test::cellScenarioJson());
  const std::vector<double> sigma = {0.5, 0.25, 0.125, 0.1, 0.2, 0.3};
  j["calibration"][1]["pose_sigma"] = sigma;
  Cell cell(j);
  const CellFirstOrderModel first = cellFirstOrderModel(cell.model, cell.scenario.delta);
  ASSERT_EQ(first.transform_covariance.size(), 2u);
  EXPECT_EQ(first.transform_covariance[0], (Eigen::Matrix<double, 6, 6>::Zero()));  // an exact pose
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b)
      EXPECT_NEAR(first.transform_covariance[1](a, b), a == b ? sigma[a] * sigma[a] : 0.0, 1e-8)
          << a << ", " << b;
  EXPECT_GT(first.shares[1].pose, 0.0);
  EXPECT_EQ(first.shares[0].pose, 0.0);
}

// Leader clearance k turns the actual pose A_L about joint axis k: d pos(A_L C^-1) / d zeta_k =
// v_k + w_k x (R_A c), (v_k, w_k) its geometric Jacobian column and c = pos(C^-1). With exact
// calibrations and only the leader's errors, m's column is minus that times sigma_k.
TEST(CellFirstOrder, TheLeadersClearanceColumnsFollowTheContactsLever) {
  nlohmann::json j = test::cellScenarioJson();
  j["robots"]["quiet"] = test::quietRobot(j);
  j["arms"][1]["robot"] = j["arms"][2]["robot"] = "quiet";
  j["cell"]["touch"]["noise_sigma"] = 0;
  j = test::withExactCalibrations(j);
  Cell cell(j);
  const CellFirstOrderModel first = cellFirstOrderModel(cell.model, cell.scenario.delta);
  const ArmModel& leader = cell.model.arm(0);
  ArmData data(leader);
  forwardKinematics(leader, data, cell.scenario.leader->q_actual);
  const Eigen::Matrix<double, 6, Eigen::Dynamic> jg = geometricJacobian(leader, data);
  int checked = 0;
  for (std::size_t i = 0; i < cell.model.inputs().size(); ++i) {
    const CellInput& in = cell.model.inputs()[i];
    if (in.source != CellSource::kTaskClearance) continue;
    for (std::size_t f = 0; f < 2; ++f) {
      const Eigen::Vector3d lever =
          data.tool_pose.linear() * cell.model.followers()[f].contact_inverse.translation();
      const Eigen::Vector3d expected =
          -in.sigma * (jg.col(in.index).head<3>() + jg.col(in.index).tail<3>().cross(lever));
      const Eigen::Vector3d got =
          first.jacobian.block<3, 1>(3 * static_cast<Eigen::Index>(f), static_cast<Eigen::Index>(i));
      EXPECT_LT((got - expected).norm(), 1e-6 * expected.norm() + 1e-9) << "input " << i << " follower " << f;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 12);
  // The leader's errors alone leave the two mismatches exactly dependent: no joint density.
  EXPECT_TRUE(std::isnan(first.pair_pf(0, 1)));
  EXPECT_NE(first.note.find("exactly dependent"), std::string::npos) << first.note;
}

TEST(CellFirstOrder, SharesAddUpAndTheProbabilitiesAreTheGaussianModels) {
  Cell cell(test::cellScenarioJson());
  const CellFirstOrderModel first = cellFirstOrderModel(cell.model, cell.scenario.delta);
  ASSERT_EQ(first.followers.size(), 2u);
  for (std::size_t f = 0; f < 2; ++f) {
    const CellVarianceShare& s = first.shares[f];
    double total = s.leader + s.follower + s.other_followers + s.noise + s.sensor + s.pose;
    for (const auto& [frames, share] : s.touches) total += share;
    EXPECT_NEAR(total, 1.0, 1e-12) << "follower " << f;
    EXPECT_EQ(s.other_followers, 0.0);  // R2 and R3 are calibrated to R1 each on its own
    EXPECT_GT(s.leader, 0.0);
    EXPECT_GT(s.touches.size(), 0u);
    const double pf = first.followers[f].linear_exact.pf;
    EXPECT_GT(pf, 0.0);
    EXPECT_LT(pf, 1.0);
    EXPECT_EQ(first.pair_pf(static_cast<Eigen::Index>(f), static_cast<Eigen::Index>(f)), pf);
  }
  // Followers that share the leader's errors fail together more often than independent ones would.
  ASSERT_TRUE(first.parallel_pf);
  EXPECT_EQ(*first.parallel_pf, first.pair_pf(0, 1));
  EXPECT_GT(first.pair_pf(0, 1), first.pair_pf(0, 0) * first.pair_pf(1, 1));
  EXPECT_LE(first.pair_pf(0, 1), std::min(first.pair_pf(0, 0), first.pair_pf(1, 1)));
  EXPECT_GT(first.indicator_correlation(0, 1), 0.0);
  // The paper's bounds on the cell's own marginals and pairs hold its parallel probability.
  ASSERT_GE(first.parallel_bounds.size(), 5u);
  for (const NamedInterval& bound : first.parallel_bounds)
    EXPECT_TRUE(bound.interval.lower <= *first.parallel_pf * (1 + 1e-12) &&
                *first.parallel_pf <= bound.interval.upper * (1 + 1e-12))
        << bound.name() << " [" << bound.interval.lower << ", " << bound.interval.upper << "]";
  EXPECT_NEAR(first.correlation(0, 0), 1.0, 1e-12);
  EXPECT_TRUE(first.note.empty()) << first.note;
}

}  // namespace
}  // namespace mmrel
