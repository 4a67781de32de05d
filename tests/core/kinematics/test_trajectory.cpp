// Trajectories: the waypoint profiles and the scenario's trajectory fields.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/io/scenario.hpp"
#include "mmrel/core/kinematics/pose.hpp"
#include "mmrel/core/kinematics/trajectory.hpp"
#include "trajectory_fixture.hpp"

namespace mmrel {
namespace {

using nlohmann::json;
using test::defaultJson;
using test::waypoints;
using test::withTrajectory;

std::string errorOf(const json& path, json extra = json::object()) {
  try {
    withTrajectory(path, std::move(extra));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Trajectory, LinearWaypointsAreVisitedAtEqualTimes) {
  const Trajectory t =
      interpolateWaypoints({Eigen::VectorXd::Constant(1, 0.0), Eigen::VectorXd::Constant(1, 1.0),
                            Eigen::VectorXd::Constant(1, 3.0)},
                           TrajectoryProfile::kLinear, 5, 2.0);
  ASSERT_EQ(t.t.size(), 5u);
  const double expected_q[] = {0.0, 0.5, 1.0, 2.0, 3.0};
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_DOUBLE_EQ(t.t[k], 0.5 * static_cast<double>(k));
    EXPECT_DOUBLE_EQ(t.q[k][0], expected_q[k]) << k;
  }
}

// s(u) = 10u^3 - 15u^4 + 6u^5: s(1/2) = 1/2, s(1/4) = 0.103515625, and it stops at every waypoint.
TEST(Trajectory, TheQuinticProfileStopsAtEveryWaypoint) {
  const Trajectory t =
      interpolateWaypoints({Eigen::VectorXd::Constant(1, 0.0), Eigen::VectorXd::Constant(1, 1.0),
                            Eigen::VectorXd::Constant(1, 2.0)},
                           TrajectoryProfile::kQuintic, 9, 8.0);
  EXPECT_DOUBLE_EQ(t.q[1][0], 0.103515625);
  EXPECT_DOUBLE_EQ(t.q[2][0], 0.5);
  EXPECT_DOUBLE_EQ(t.q[4][0], 1.0);
  EXPECT_DOUBLE_EQ(t.q[8][0], 2.0);
  // Zero velocity at a waypoint: the steps next to it move less than those mid-segment.
  EXPECT_LT(t.q[4][0] - t.q[3][0], t.q[3][0] - t.q[2][0]);
}

TEST(Trajectory, AScenarioReadsSamplesAndWaypointsInDegrees) {
  const json q0 = defaultJson()["arms"][0]["q"];
  json q1 = q0;
  q1[0] = q0[0].get<double>() + 10.0;
  const Scenario s = withTrajectory({{"samples", {{{"t", 0.0}, {"q", q0}}, {{"t", 0.5}, {"q", q1}}}}});
  ASSERT_TRUE(s.hasTask());
  EXPECT_EQ(s.taskTimes(), (std::vector<double>{0.0, 0.5}));
  EXPECT_NEAR(s.configurationAt(0, 1)[0] - s.configurationAt(0, 0)[0], 10.0 * kPi / 180.0, 1e-15);
  // An arm without a trajectory holds its q at every step.
  EXPECT_EQ(s.configurationAt(1, 1), s.arms[1].q);
  const Scenario w = withTrajectory(waypoints({q0, q1}, "linear", 3, 1.0));
  EXPECT_NEAR(w.configurationAt(0, 1)[0] - w.configurationAt(0, 0)[0], 5.0 * kPi / 180.0, 1e-15);
  // A time step instead of a step count: 2 s in steps of 0.25 s are 9 steps.
  const Scenario d = withTrajectory(
      {{"waypoints", {q0, q1}}, {"profile", "linear"}, {"time_step", 0.25}, {"duration", 2.0}});
  EXPECT_EQ(d.taskTimes().size(), 9u);
  EXPECT_DOUBLE_EQ(d.taskTimes()[1], 0.25);
}

TEST(Trajectory, BadTrajectoriesAreRefusedNamingTheField) {
  const json q = defaultJson()["arms"][0]["q"];
  EXPECT_NE(errorOf({{"samples", {{{"t", 1.0}, {"q", q}}, {{"t", 1.0}, {"q", q}}}}})
                .find("/arms/0/trajectory/samples/1/t: expected times in increasing order, got 1"),
            std::string::npos);
  EXPECT_NE(errorOf({{"samples", {{{"t", 0.0}, {"q", {1, 2}}}}}}).find("/arms/0/trajectory/samples/0/q"),
            std::string::npos);
  EXPECT_NE(errorOf(waypoints({q, q}, "cubic", 3, 1.0)).find("/arms/0/trajectory/profile"),
            std::string::npos);
  EXPECT_NE(
      errorOf(waypoints({q, q}, "linear", 1, 1.0)).find("/arms/0/trajectory/steps: expected an integer"),
      std::string::npos);
  EXPECT_NE(errorOf(waypoints({q, q}, "linear", 3, -1.0)).find("/arms/0/trajectory/duration"),
            std::string::npos);
  EXPECT_NE(errorOf(waypoints({q}, "linear", 3, 1.0)).find("/arms/0/trajectory/waypoints"),
            std::string::npos);
  json step_and_count = waypoints({q, q}, "linear", 3, 1.0);
  step_and_count["time_step"] = 0.5;
  EXPECT_NE(errorOf(step_and_count).find("exactly one of \"steps\" and \"time_step\""), std::string::npos);
  json uneven = {{"waypoints", {q, q}}, {"profile", "linear"}, {"time_step", 0.3}, {"duration", 1.0}};
  EXPECT_NE(errorOf(uneven).find("/arms/0/trajectory/time_step: expected a time step dividing the duration"),
            std::string::npos);
  json both = waypoints({q, q}, "linear", 3, 1.0);
  both["samples"] = json::array();
  EXPECT_NE(errorOf(both).find("exactly one of"), std::string::npos);
  EXPECT_NE(errorOf(waypoints({q, q}, "linear", 3, 1.0), {{"time_model", {{"clearance", "sometimes"}}}})
                .find("/time_model/clearance: expected \"fixed\", \"independent\" or \"correlated\""),
            std::string::npos);
  EXPECT_NE(errorOf(waypoints({q, q}, "linear", 3, 1.0), {{"time_model", {{"clearance", "correlated"}}}})
                .find("/time_model/correlation_time: required field is missing"),
            std::string::npos);
  // A general system mixing arms and followers is not analysed along a task yet: refused by name.
  const json mixed = {{"leader", defaultJson()["leader"]},
                      {"contacts", defaultJson()["contacts"]},
                      {"system", {{"k_out_of_n", {{"k", 1}, {"of", {"R2", "R2'"}}}}}}};
  EXPECT_NE(errorOf(waypoints({q, q}, "linear", 3, 1.0), mixed)
                .find("/system: mixes arms at their desired configurations and followers"),
            std::string::npos)
      << errorOf(waypoints({q, q}, "linear", 3, 1.0), mixed);
  // Two trajectories on different time grids.
  json j = defaultJson();
  j.erase("leader");
  j.erase("contacts");
  j["arms"][0]["trajectory"] = waypoints({q, q}, "linear", 3, 1.0);
  j["arms"][1]["trajectory"] = waypoints({j["arms"][1]["q"], j["arms"][1]["q"]}, "linear", 4, 1.0);
  EXPECT_THROW(parseScenario(j.dump()), InputError);
  // A leader's trajectory on another grid than an arm's.
  json led = defaultJson();
  led["arms"][0]["trajectory"] = waypoints({q, q}, "linear", 3, 1.0);
  led["leader"]["trajectory"] = waypoints({q, q}, "linear", 4, 1.0);
  try {
    parseScenario(led.dump());
    ADD_FAILURE() << "two grids accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/leader/trajectory: its steps differ"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace mmrel
