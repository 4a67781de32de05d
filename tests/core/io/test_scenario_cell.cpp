// The scenario's `cell` and the calibrations the arms record by touching points: the touches define the
// points (their nominal tool points), which must be those of one rigid transform; every field's error
// names its JSON path and the value.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/io/scenario.hpp"
#include "mmrel/core/kinematics/arm.hpp"
#include "mmrel/core/kinematics/pose.hpp"
#include "scenario_json.hpp"

namespace mmrel {
namespace {

using nlohmann::json;

// The message of parsing j, which must fail, contains every part.
void expectRejected(const json& j, std::initializer_list<const char*> parts) {
  const std::string message = test::inputErrorOf([&] { test::scenarioFrom(j); });
  ASSERT_FALSE(message.empty()) << "accepted: " << j.dump().substr(0, 200);
  for (const char* part : parts) EXPECT_NE(message.find(part), std::string::npos) << message;
}

TEST(CellScenario, TouchesDefineThePointsAndReproduceThePapersTransforms) {
  const Scenario s = test::scenarioFrom(test::cellScenarioJson());
  ASSERT_TRUE(s.cell);
  EXPECT_EQ(s.cell->touch_clearance, TouchClearance::kFresh);
  EXPECT_EQ(s.cell->leader, LeaderPoseSource::kReported);
  EXPECT_EQ(s.cell->touch_noise_sigma, 0.02);
  for (const CalibrationSpec& c : s.calibration) {
    ASSERT_TRUE(c.touched());
    ASSERT_EQ(c.points_in_first.size(), 4u);
    const ArmModel first = s.robotOf(s.arms[static_cast<std::size_t>(s.armIndex(c.first))]).model();
    for (std::size_t k = 0; k < 4; ++k)
      EXPECT_EQ(c.points_in_first[k], toolPoint(first, c.touch_q_first[k])) << k;
  }
  // The error-free cell's calibrations are the paper's: R1-R2 its two-point estimate, R1-R3 its pose.
  const SystemGeometry g = computeSystemGeometry(s);
  const Pose6 r2 = poseFromTransform(g.calibrations[0].transform);
  const Pose6 r3 = poseFromTransform(g.calibrations[1].transform);
  const Pose6 paper_r2 = {610.324381616422, 99.99320357930782, 2.92, 0.0, 0.0, -127.99993762110387};
  const Pose6 paper_r3 = {95.12, 331.62, 1.56, 0.0, 0.0, -112.0};
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_NEAR(r2[k], paper_r2[k], 1e-6) << k;
    EXPECT_NEAR(r3[k], paper_r3[k], 1e-6) << k;
  }
}

TEST(CellScenario, GivenPointsMustBeTheTouchesNominalPoints) {
  json j = test::cellScenarioJson();
  const Scenario s = test::scenarioFrom(j);
  json first = json::array(), second = json::array();
  for (std::size_t k = 0; k < 4; ++k) {
    const Eigen::Vector3d& p = s.calibration[0].points_in_first[k];
    const Eigen::Vector3d& q = s.calibration[0].points_in_second[k];
    first.push_back({p.x(), p.y(), p.z()});
    second.push_back({q.x(), q.y(), q.z()});
  }
  j["calibration"][0]["points_in_first"] = first;
  j["calibration"][0]["points_in_second"] = second;
  EXPECT_NO_THROW(test::scenarioFrom(j));
  j["calibration"][0]["points_in_first"][2][0] = first[2][0].get<double>() + 0.01;
  expectRejected(j,
                 {"/calibration/0/points_in_first/2", "differs from the nominal tool point", "by 0.00999"});
}

TEST(CellScenario, TouchesThatNoRigidTransformFitsNameTheResidual) {
  json j = test::cellScenarioJson();
  j["calibration"][0]["touch_q_first"][0][0] = 30.0;
  expectRejected(j, {"/calibration/0", "not consistent with one rigid transform", "least-squares",
                     "a residual of 32.3"});
  j = test::cellScenarioJson();
  j["calibration"][1]["touch_q_second"].erase(3);
  expectRejected(j, {"/calibration/1/touch_q_second", "as many configurations as touch_q_first (4)"});
  j = test::cellScenarioJson();
  j["calibration"][1]["touch_q_first"][0].erase(5);
  expectRejected(j, {"/calibration/1/touch_q_first/0", "expected an array of 6 elements"});
  j = test::cellScenarioJson();
  for (int k = 0; k < 61; ++k) {  // 65 touches: beyond the limit
    j["calibration"][1]["touch_q_first"].push_back(j["calibration"][1]["touch_q_first"][0]);
    j["calibration"][1]["touch_q_second"].push_back(j["calibration"][1]["touch_q_second"][0]);
  }
  expectRejected(j, {"/calibration/1/touch_q_first", "at most 64 touch configurations (got 65)"});
  j = test::cellScenarioJson();
  j["calibration"][1]["method"] = "two-point";
  expectRejected(j, {"/calibration/1/method", "two-point takes exactly 2 point pairs"});
}

TEST(CellScenario, UnderACellEveryPointCalibrationIsTouched) {
  json j = test::cellScenarioJson();
  json& c = j["calibration"][1];
  c.erase("touch_q_first");
  c.erase("touch_q_second");
  c["points_in_first"] = {{0, 0, 0}, {100, 0, 0}, {0, 100, 0}};
  c["points_in_second"] = {{0, 0, 0}, {100, 0, 0}, {0, 100, 0}};
  expectRejected(j, {"/calibration/1 (R1, R3)", "give touch_q_first and touch_q_second"});
  j.erase("cell");
  EXPECT_NO_THROW(test::scenarioFrom(j));  // the idealized cell takes points as they are
}

TEST(CellScenario, PoseSigmaBelongsToAGivenPoseUnderACell) {
  json j = test::cellScenarioJson();
  json& c = j["calibration"][1];
  c = {{"frames", {"R1", "R3"}},
       {"pose", {95.12, 331.62, 1.56, 0, 0, -112}},
       {"pose_sigma", {0.1, 0.1, 0.1, 0, 0, 0.05}}};
  const Scenario s = test::scenarioFrom(j);
  ASSERT_TRUE(s.calibration[1].pose_sigma);
  EXPECT_EQ((*s.calibration[1].pose_sigma)[5], 0.05);
  j["calibration"][1]["pose_sigma"][4] = -1;
  expectRejected(j, {"/calibration/1/pose_sigma/4", "expected a number >= 0"});
  j["calibration"][1]["pose_sigma"][4] = 0;
  j.erase("cell");
  expectRejected(j, {"/calibration/1/pose_sigma", "applies to the cell as built"});
  j = test::cellScenarioJson();
  j["calibration"][0]["pose_sigma"] = {1, 1, 1, 0, 0, 0};
  expectRejected(j, {"/calibration/0/pose_sigma", "applies to a calibration given as a pose"});
}

TEST(CellScenario, TheCellsFieldsNameTheirErrors) {
  json j = test::cellScenarioJson();
  j["cell"]["leader"] = {{"sensed", {{"sigma", 0.05}}}};
  const Scenario sensed = test::scenarioFrom(j);
  EXPECT_EQ(sensed.cell->leader, LeaderPoseSource::kSensed);
  EXPECT_EQ(sensed.cell->sensor_sigma, 0.05);
  j["cell"]["leader"] = "sensed";
  expectRejected(j, {"/cell/leader", "a sensed leader takes its sensor's noise"});
  j["cell"]["leader"] = "guessed";
  expectRejected(j, {"/cell/leader", "expected \"reported\""});
  j["cell"]["leader"] = {{"sensed", {{"sigma", -0.1}}}};
  expectRejected(j, {"/cell/leader/sensed/sigma", "expected a number >= 0"});
  j = test::cellScenarioJson();
  j["cell"]["touch"]["clearance"] = "often";
  expectRejected(j, {"/cell/touch/clearance", "expected \"fresh\" or \"shared\""});
  j = test::cellScenarioJson();
  j["cell"]["touch"]["noise_sigma"] = -0.01;
  expectRejected(j, {"/cell/touch/noise_sigma", "expected a number >= 0"});
  j = test::cellScenarioJson();
  j["cell"]["touches"] = 4;
  expectRejected(j, {"/cell/touches", "unknown field"});
  j = test::cellScenarioJson();
  j.erase("leader");
  j.erase("contacts");
  expectRejected(j, {"/cell", "needs a /leader"});
}

}  // namespace
}  // namespace mmrel
