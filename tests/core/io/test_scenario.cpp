#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/io/scenario.hpp"
#include "mmrel/core/kinematics/pose.hpp"
#include "mmrel/mc/validation/default_scenario.hpp"
#include "scenario_json.hpp"
#include "test_support.hpp"

namespace mmrel {
namespace {

using nlohmann::json;

json paperJson() {
  return json::parse(defaultScenarioText());
}

TEST(Scenario, EmbeddedDefaultIsTheShippedExample) {
  std::ifstream in(std::string(MMREL_SOURCE_DIR) + "/examples/paper-section-4.json");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(json::parse(text.str()), paperJson());
}

TEST(Scenario, DefaultParsesToThePaperExample) {
  const Scenario s = defaultScenario();
  EXPECT_EQ(s.name, "paper-section-4");
  EXPECT_DOUBLE_EQ(s.delta, 2.5);
  ASSERT_EQ(s.arms.size(), 3u);
  EXPECT_EQ(s.arms[1].name, "R2");
  EXPECT_NEAR(radToDeg(s.arms[1].q[2]), -162.57, 1e-12);
  const RobotSpec& robot = s.robots.at("six-axis");
  ASSERT_EQ(robot.links.size(), 6u);
  EXPECT_NEAR(radToDeg(robot.links[1].offset), -90.0, 1e-12);
  EXPECT_NEAR(robot.random.sigma_a[1], 0.32, 1e-15);
  EXPECT_NEAR(robot.random.sigma_d[3], 0.31, 1e-15);
  EXPECT_NEAR(radToDeg(robot.random.sigma_clearance[4]), 0.5, 1e-12);
  EXPECT_EQ(s.correlation.kind, CorrelationSpec::Kind::kCommon);
  EXPECT_DOUBLE_EQ(s.correlation.rho, 0.8);
  ASSERT_EQ(s.calibration.size(), 2u);
  EXPECT_EQ(s.calibration[0].method, CalibrationMethod::kTwoPoint);
  EXPECT_TRUE(s.calibration[1].pose.has_value());
  ASSERT_TRUE(s.leader.has_value());
  EXPECT_EQ(s.leader->arm, "R1");
  EXPECT_EQ(s.contacts.size(), 2u);
}

TEST(Scenario, OptionalSectionsAndPerJointClearance) {
  json j = paperJson();
  j.erase("calibration");
  j.erase("leader");
  j.erase("contacts");
  j["robots"]["six-axis"]["clearance_sigma"] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  const Scenario s = parseScenario(j.dump());
  EXPECT_FALSE(s.hasLeaderFollower());
  EXPECT_NEAR(radToDeg(s.robots.at("six-axis").random.sigma_clearance[5]), 0.6, 1e-12);
}

// Each bad file is rejected with a message that names the JSON path and the offending value.
void expectRejected(const json& j, const std::string& path, const std::string& value) {
  try {
    parseScenario(j.dump(), "test.json");
    FAIL() << "accepted a bad scenario; expected an error at " << path;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("test.json"), std::string::npos) << what;
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(value), std::string::npos) << what;
  }
}

TEST(Scenario, WrongType) {
  json j = paperJson();
  j["delta"] = "2.5";
  expectRejected(j, "/delta", "\"2.5\"");
  j = paperJson();
  j["arms"][0]["q"][3] = true;
  expectRejected(j, "/arms/0/q/3", "true");
}

TEST(Scenario, MissingField) {
  json j = paperJson();
  j["robots"]["six-axis"]["dh"][2].erase("alpha");
  expectRejected(j, "/robots/six-axis/dh/2/alpha", "missing");
  j = paperJson();
  j.erase("delta");
  expectRejected(j, "/delta", "missing");
}

TEST(Scenario, UnknownRobotArmAndField) {
  json j = paperJson();
  j["arms"][1]["robot"] = "seven-axis";
  expectRejected(j, "/arms/1/robot", "\"seven-axis\"");
  j = paperJson();
  j["leader"]["arm"] = "R9";
  expectRejected(j, "/leader/arm", "\"R9\"");
  j = paperJson();
  j["robots"]["six-axis"]["clearence_sigma"] = 0.5;
  expectRejected(j, "/robots/six-axis/clearence_sigma", "unknown field");
}

TEST(Scenario, WrongArrayLength) {
  json j = paperJson();
  j["arms"][0]["q"].erase(5);
  expectRejected(j, "/arms/0/q", "6 elements");
  j = paperJson();
  j["robots"]["six-axis"]["sigma"]["a"].push_back(0.1);
  expectRejected(j, "/robots/six-axis/sigma/a", "6 elements");
  j = paperJson();
  j["contacts"]["R2"] = {1, 2, 3};
  expectRejected(j, "/contacts/R2", "6 elements");
}

TEST(Scenario, NaN) {
  json j = paperJson();
  j["delta"] = "NaN";
  expectRejected(j, "/delta", "\"NaN\"");
  // A bare NaN literal is not JSON at all.
  std::string text = paperJson().dump();
  text.replace(text.find("\"delta\":2.5"), 11, "\"delta\":NaN");
  EXPECT_THROW(parseScenario(text), InputError);
}

TEST(Scenario, NegativeSigma) {
  json j = paperJson();
  j["robots"]["six-axis"]["sigma"]["d"][0] = -0.33;
  expectRejected(j, "/robots/six-axis/sigma/d/0", "-0.33");
  j = paperJson();
  j["robots"]["six-axis"]["clearance_sigma"] = -0.5;
  expectRejected(j, "/robots/six-axis/clearance_sigma", "-0.5");
}

TEST(Scenario, RhoOutOfRange) {
  json j = paperJson();
  j["correlation"]["rho"] = 1.2;
  expectRejected(j, "/correlation/rho", "1.2");
  j = paperJson();
  j["correlation"]["rho"] = {{1, 0.5, 0.5}, {0.5, 1, -1.5}, {0.5, -1.5, 1}};
  expectRejected(j, "/correlation/rho/1/2", "-1.5");
  j = paperJson();
  j["correlation"]["rho"] = "guess";
  expectRejected(j, "/correlation/rho", "\"guess\"");
}

// Found by the second hardening campaign: clearances drawn afresh along a task with a common-cause
// coupling were accepted, and ran with --analytic-only (sampling refused them only later).
TEST(Scenario, ClearancesThatChangeInTimeRefuseACoupling) {
  json j = paperJson();
  j["time_model"] = {{"clearance", "independent"}};
  j["correlation"] = {{"input_coupling", 0.5}};
  test::expectInputError([&] { parseScenario(j.dump(), "t.json"); },
                         {"/time_model/clearance: with correlation.input_coupling 0.5, clearances that "
                          "change in time need an input_coupling of 0, got \"independent\""});
  j["correlation"]["input_coupling"] = 0.0;
  EXPECT_NO_THROW(parseScenario(j.dump(), "t.json"));
  j["time_model"] = {{"clearance", "fixed"}};
  j["correlation"]["input_coupling"] = 0.5;
  EXPECT_NO_THROW(parseScenario(j.dump(), "t.json"));
}

TEST(Scenario, CouplingOutsideUnitInterval) {
  json j = paperJson();
  j["correlation"]["input_coupling"] = 1.0;
  expectRejected(j, "/correlation/input_coupling", "1");
  j["correlation"]["input_coupling"] = -0.1;
  expectRejected(j, "/correlation/input_coupling", "-0.1");
}

TEST(Scenario, CalibrationEntryNeedsPointsOrPose) {
  json j = paperJson();
  j["calibration"][1]["points_in_first"] = {{1, 2, 3}, {4, 5, 6}};
  expectRejected(j, "/calibration/1", "either");
  j = paperJson();
  j["calibration"][0]["points_in_second"].erase(1);
  expectRejected(j, "/calibration/0/points_in_second", "as many points");
}

TEST(Scenario, EveryCalibrationMethodRecoversTheTransformFromExactPoints) {
  // T_R1^R2: a rotation of 30 deg about z and a shift; the points in R1 are T times the points in R2.
  const Transform t =
      Eigen::Translation3d(100.0, 200.0, 5.0) * Eigen::AngleAxisd(0.5236, Eigen::Vector3d::UnitZ());
  const std::vector<Eigen::Vector3d> in_second = {
      {400.0, 0.0, 600.0}, {0.0, 450.0, 580.0}, {-300.0, -50.0, 700.0}};
  json first = json::array(), second = json::array();
  for (const Eigen::Vector3d& p : in_second) {
    const Eigen::Vector3d q = t * p;
    first.push_back({q.x(), q.y(), q.z()});
    second.push_back({p.x(), p.y(), p.z()});
  }
  for (const char* method : {"two-point", "least-squares", "umeyama"}) {
    json j = paperJson();
    const bool two = std::string(method) == "two-point";
    j["calibration"][0]["points_in_first"] = two ? json{first[0], first[1]} : first;
    j["calibration"][0]["points_in_second"] = two ? json{second[0], second[1]} : second;
    j["calibration"][0]["method"] = method;
    const CalibrationOutcome c = computeSystemGeometry(parseScenario(j.dump())).calibrations.at(0);
    EXPECT_STREQ(toString(c.method), method);
    EXPECT_EQ(c.two_point.has_value(), two) << method;
    EXPECT_LT(c.residual_rms_mm, 1e-9) << method;
    EXPECT_LT((c.transform.matrix() - t.matrix()).cwiseAbs().maxCoeff(), 1e-9) << method;
  }
}

TEST(Scenario, CalibrationsThatCannotBeUsedNameTheEntry) {
  json j = paperJson();
  j["calibration"][0]["points_in_first"][1] = j["calibration"][0]["points_in_first"][0];
  test::expectInputError([&] { computeSystemGeometry(parseScenario(j.dump())); },
                         {"/calibration/0: ", "point"});
  j = paperJson();
  j["calibration"].push_back({{"frames", {"R2", "R3"}}, {"pose", {0, 0, 0, 0, 0, 0}}});
  test::expectInputError([&] { computeSystemGeometry(parseScenario(j.dump())); },
                         {"/calibration/2/frames", "\"R2\" and \"R3\" are already connected"});
  j = paperJson();
  j["calibration"].erase(1);
  test::expectInputError([&] { computeSystemGeometry(parseScenario(j.dump())); },
                         {"no chain of calibrations connects the leader \"R1\" to the follower \"R3\""});
}

TEST(Scenario, MalformedJson) {
  try {
    parseScenario("{\"delta\": 2.5,", "broken.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.json: malformed JSON"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadScenarioFile("/nonexistent/file.json"), InputError);
}

}  // namespace
}  // namespace mmrel

namespace mmrel {
namespace {

TEST(Scenario, DuplicateKeysAreRefusedNamingThePath) {
  std::string text(defaultScenarioText());
  const std::size_t at = text.find("\"delta\"");
  ASSERT_NE(at, std::string::npos);
  text.insert(at, "\"delta\": -1, ");
  try {
    parseScenario(text, "dup.json");
    FAIL() << "a duplicate key was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dup.json: /delta: duplicate key"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parseScenario(R"({"robots": {"a": {"dh": [], "dh": []}}})", "x"), InputError);
}

TEST(Scenario, DeepNestingIsRefusedBeforeAnythingRecurses) {
  for (int depth : {65, 100000}) {
    const std::string text = "{\"name\": " + std::string(static_cast<std::size_t>(depth), '[') +
                             std::string(static_cast<std::size_t>(depth), ']') + "}";
    try {
      parseScenario(text, "deep.json");
      FAIL() << depth;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("nested deeper than 64 levels"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("deep.json: /name/0/0/"), std::string::npos) << e.what();
    }
  }
}

TEST(Scenario, AFileWithoutEndIsRefusedAtTheSizeLimit) {
  try {
    loadScenarioFile("/dev/zero");
    FAIL() << "/dev/zero was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/zero: larger than 64 MiB"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadScenarioFile("/no/such/file.json"), InputError);
}

// Regressions of the hostile-input findings (issue "Hardening"): each failed, crashed or hung
// before its fix.
using test::inputErrorOf;
using test::paperScenarioJson;
using test::scenarioFrom;

// q + 360e15 deg: the clearances (1e-2 rad) vanished next to the angle and the sampler found no
// failure. Angles are reduced exactly to [-180, 180] on load.
TEST(Scenario, JointAnglesAreReducedExactly) {
  for (double deg : {0.0, 22.25, -162.57, 180.0, -180.0, 113.46}) EXPECT_EQ(angleToRad(deg), degToRad(deg));
  const double turns = 360.0 * 1048576.0;  // exact in double, as is 22.25 + turns
  json j = paperScenarioJson();
  j["arms"][0]["q"][1] = 22.25 + turns;
  j["arms"][1]["q"][2] = -162.57 - 360.0;
  const Scenario shifted = scenarioFrom(j), plain = scenarioFrom(paperScenarioJson());
  EXPECT_EQ(shifted.arms[0].q, plain.arms[0].q);
  EXPECT_NEAR(shifted.arms[1].q[2], plain.arms[1].q[2], 1e-15);
  j["arms"][0]["q"][1] = 22.25 + 360e15;  // not exact: the reduced angle is that of the double
  const Scenario huge = scenarioFrom(j);
  EXPECT_LE(std::fabs(huge.arms[0].q[1]), kPi);
}

TEST(Scenario, AbsurdMagnitudesAreErrorsNamingTheField) {
  json j = paperScenarioJson();
  j["robots"]["six-axis"]["sigma"]["a"][1] = 1e200;
  std::string error = inputErrorOf([&] { scenarioFrom(j); });
  EXPECT_NE(error.find("/robots/six-axis/sigma/a/1: expected a magnitude of at most"), std::string::npos)
      << error;
  EXPECT_NE(error.find("1e+200"), std::string::npos) << error;
  j = paperScenarioJson();
  j["robots"]["six-axis"]["dh"][1]["a"] = -2e9;
  error = inputErrorOf([&] { scenarioFrom(j); });
  EXPECT_NE(error.find("/robots/six-axis/dh/1/a"), std::string::npos) << error;
  j = paperScenarioJson();
  j["robots"]["six-axis"]["clearance_sigma"] = 90.5;
  error = inputErrorOf([&] { scenarioFrom(j); });
  EXPECT_NE(error.find("/robots/six-axis/clearance_sigma: expected a magnitude of at most 90 deg"),
            std::string::npos)
      << error;
  // A number beyond a double: the place, not only nlohmann's message.
  std::string text = paperScenarioJson().dump();
  text.replace(text.find("\"delta\":2.5"), 11, "\"delta\":1e999");
  error = inputErrorOf([&] { parseScenario(text, "big.json"); });
  EXPECT_EQ(error, "big.json: /delta: the number 1e999 is beyond the range of a double (about 1.8e308)");
}

}  // namespace
}  // namespace mmrel
