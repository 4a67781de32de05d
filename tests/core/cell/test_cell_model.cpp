// The cell as built, exactly (core/cell/cell_model.hpp): without errors every follower's mismatch is 0;
// with the leader's errors alone it is pos(R_L C^-1) - pos(A_L C^-1), not the leader's tool-point
// error (its rotation acts through the contact's lever); a perfect sensor removes the leader's part and
// a noisy one passes its noise on; a base-height error (d_1) of any arm is cancelled exactly by the
// calibrations the arms record themselves.
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cell_fixture.hpp"
#include "mmrel/core/cell/cell_model.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/io/scenario.hpp"

namespace mmrel {
namespace {

using nlohmann::json;

// Only the arms in `noisy` keep the paper's errors; the touch noise is 0.
json onlyErrorsOf(json j, const std::vector<std::string>& noisy) {
  j["robots"]["quiet"] = test::quietRobot(j);
  for (json& arm : j["arms"])
    if (std::find(noisy.begin(), noisy.end(), arm["name"].get<std::string>()) == noisy.end())
      arm["robot"] = "quiet";
  j["cell"]["touch"]["noise_sigma"] = 0;
  return j;
}

struct Cell {
  explicit Cell(const json& j)
      : scenario(test::scenarioFrom(j)), model(scenario, computeSystemGeometry(scenario)), workspace(model) {}
  Scenario scenario;
  CellModel model;
  CellWorkspace workspace;
  CellOutcome outcome;
  const CellOutcome& at(const std::vector<double>& z) {
    evaluateCell(model, z, workspace, outcome);
    return outcome;
  }
};

std::vector<double> normals(std::size_t n, std::uint64_t seed, double scale = 1.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::vector<double> z(n);
  for (double& v : z) v = scale * normal(rng);
  return z;
}

TEST(CellModel, WithoutErrorsEveryMismatchIsZero) {
  for (const char* leader : {"reported", "sensed"}) {
    json j = test::cellScenarioJson();
    if (std::string(leader) == "sensed") j["cell"]["leader"] = {{"sensed", {{"sigma", 0.1}}}};
    Cell cell(j);
    // 3 arms x (a, d: 3 + 3 nonzero; 6 clearances) in the task; 2 x 4 touches x 2 arms x (6 + 3 noise).
    EXPECT_EQ(cell.model.inputs().size(), 3u * 12u + 16u * 9u + (std::string(leader) == "sensed" ? 3u : 0u));
    const CellOutcome& o = cell.at(std::vector<double>(cell.model.inputs().size(), 0.0));
    ASSERT_EQ(o.mismatch.size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) {
      EXPECT_LT(o.mismatch[i].norm(), 1e-9) << leader << " follower " << i;
      EXPECT_LT((o.q[i] - cell.model.followers()[i].q_nominal).norm(), 1e-9);
    }
    EXPECT_EQ(o.closed_form, 0);
  }
  // Every sigma 0: no inputs, and nothing moves.
  Cell quiet(onlyErrorsOf(test::cellScenarioJson(), {}));
  EXPECT_TRUE(quiet.model.inputs().empty());
  for (const Eigen::Vector3d& m : quiet.at({}).mismatch) EXPECT_LT(m.norm(), 1e-9);
}

TEST(CellModel, TheLeadersErrorsAloneActThroughTheContactsLever) {
  Cell cell(test::withExactCalibrations(onlyErrorsOf(test::cellScenarioJson(), {"R1"})));
  const ArmModel& leader = cell.model.arm(0);
  double largest_lever = 0.0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const std::vector<double> z = normals(cell.model.inputs().size(), seed);
    ArmDeviation d{Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(6)};
    for (std::size_t k = 0; k < z.size(); ++k) {
      const CellInput& in = cell.model.inputs()[k];
      ASSERT_EQ(in.arm, 0);  // the leader's link dimensions and task clearances, nothing else
      if (in.source == CellSource::kLink) d.setStacked(in.index, in.sigma * z[k]);
      if (in.source == CellSource::kTaskClearance) d.clearance[in.index] = in.sigma * z[k];
    }
    ArmData data(leader);
    forwardKinematics(leader, data, cell.scenario.leader->q_actual, &d);
    const Transform& actual = data.tool_pose;
    const Transform& reported = cell.model.reportedLeaderPose();
    const CellOutcome& o = cell.at(z);
    for (std::size_t i = 0; i < 2; ++i) {
      const Transform& c = cell.model.followers()[i].contact_inverse;
      const Eigen::Vector3d expected = (reported * c).translation() - (actual * c).translation();
      EXPECT_LT((o.mismatch[i] - expected).norm(), 1e-8) << "seed " << seed << " follower " << i;
      const Eigen::Vector3d tool_point_error = reported.translation() - actual.translation();
      largest_lever = std::max(largest_lever, (expected - tool_point_error).norm());
    }
  }
  EXPECT_GT(largest_lever, 0.1) << "the rotation's lever should move the mismatch by more than 0.1 mm";
}

TEST(CellModel, ASensedLeaderPassesOnItsSensorsNoiseAlone) {
  json j = test::withExactCalibrations(onlyErrorsOf(test::cellScenarioJson(), {"R1"}));
  j["cell"]["leader"] = {{"sensed", {{"sigma", 0.0}}}};
  Cell perfect(j);
  for (std::uint64_t seed = 1; seed <= 5; ++seed)
    for (const Eigen::Vector3d& m : perfect.at(normals(perfect.model.inputs().size(), seed)).mismatch)
      EXPECT_LT(m.norm(), 1e-8) << "seed " << seed;
  j = test::withExactCalibrations(onlyErrorsOf(test::cellScenarioJson(), {}));
  j["cell"]["leader"] = {{"sensed", {{"sigma", 0.2}}}};
  Cell noisy(j);
  ASSERT_EQ(noisy.model.inputs().size(), 3u);
  const std::vector<double> z = normals(3, 7);
  const Eigen::Vector3d noise = 0.2 * Eigen::Vector3d(z[0], z[1], z[2]);
  for (const Eigen::Vector3d& m : noisy.at(z).mismatch) EXPECT_LT((m - noise).norm(), 1e-9);
}

// A d_1 error shifts an arm's whole chain along its base z. The arm records every touched point that
// much lower, so the estimate (a rotation about z, least squares) moves that base by the same amount:
// a follower's own shift is cancelled where it aims, the leader's is carried to where the followers aim.
TEST(CellModel, ABaseHeightErrorOfAnyArmIsCancelledByTheRecordedCalibration) {
  json j = onlyErrorsOf(test::cellScenarioJson(), {});
  for (const char* arm : {"R1", "R2", "R3"}) {
    j["robots"][std::string("base-") + arm] = test::quietRobot(j);
    j["robots"][std::string("base-") + arm]["sigma"]["d"] = {0.5 + (arm[1] - '1'), 0, 0, 0, 0, 0};
  }
  for (json& arm : j["arms"]) arm["robot"] = "base-" + arm["name"].get<std::string>();
  Cell cell(j);
  ASSERT_EQ(cell.model.inputs().size(), 3u);
  for (std::uint64_t seed = 1; seed <= 10; ++seed)
    for (const Eigen::Vector3d& m : cell.at(normals(3, seed, 3.0)).mismatch) EXPECT_LT(m.norm(), 1e-8);
  // With exact calibrations the same errors do not cancel.
  Cell exact(test::withExactCalibrations(j));
  double largest = 0.0;
  for (const Eigen::Vector3d& m : exact.at({1.0, 1.0, 1.0}).mismatch) largest = std::max(largest, m.norm());
  EXPECT_GT(largest, 0.4);
}

// R2's wrist is near its singularity (theta_5 + offset 3.5 deg): its theta_4 and theta_6 swing by tenths
// of a radian. Newton from the nominal configuration converges, mostly on the nominal branch; where it
// does not, the closed form's solution on that branch decides.
TEST(CellModel, TheCellsErrorsMoveEveryFollowerAndNewtonStaysOnTheBranch) {
  Cell cell(test::cellScenarioJson());
  int steps = 0, fallbacks = 0;
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    const CellOutcome& o = cell.at(normals(cell.model.inputs().size(), seed));
    for (std::size_t i = 0; i < 2; ++i) {
      EXPECT_GT(o.mismatch[i].norm(), 1e-3);
      const ArmModel& arm = cell.model.arm(cell.model.followers()[i].component.arm);
      EXPECT_EQ(ikBranchOf(arm, o.q[i]), ikBranchOf(arm, cell.model.followers()[i].q_nominal));
    }
    steps += o.newton_iterations;
    fallbacks += o.closed_form;
  }
  // Seen: 403 Newton steps for 100 solves, 6 of them left to the closed form (R2's wrist crossing its
  // singularity, or R3's target 2.7 deg off with these touches' rotation error).
  EXPECT_LE(fallbacks, 10);
  EXPECT_LE(steps, 100 * 5) << "Newton from the nominal configuration converges in a few steps";
}

TEST(CellModel, BadInputIsAnErrorNamingIt) {
  Cell cell(test::cellScenarioJson());
  EXPECT_NE(test::inputErrorOf([&] { cell.at({1.0}); }).find("evaluateCell: expected 180 inputs, got 1"),
            std::string::npos);
  json j = test::cellScenarioJson();
  j.erase("cell");
  const Scenario idealized = test::scenarioFrom(j);
  EXPECT_NE(test::inputErrorOf([&] {
              CellModel(idealized, computeSystemGeometry(idealized));
            }).find("has no top-level \"cell\""),
            std::string::npos);
}

}  // namespace
}  // namespace mmrel
