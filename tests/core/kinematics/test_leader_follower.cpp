#include <gtest/gtest.h>

#include "mmrel/core/geometry/system_geometry.hpp"
#include "paper_fixture.hpp"

namespace mmrel {
namespace {

// docs/reproduction.md: Eq. 30 reproduces the paper's targets within 0.03 mm / 0.01 deg.
void expectPose(const Transform& t, const Pose6& printed) {
  const Pose6 p = poseFromTransform(t);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(p[i], printed[i], 0.03) << "component " << i;
  for (int i = 3; i < 6; ++i) EXPECT_NEAR(p[i], printed[i], 0.01) << "component " << i;
}

TEST(LeaderFollower, Eq30TargetsOfThePaper) {
  const SystemGeometry g = computeSystemGeometry(test::paperScenario());
  ASSERT_TRUE(g.leader.has_value());
  ASSERT_EQ(g.followers.size(), 2u);
  EXPECT_EQ(g.followers[0].name, "R2");
  EXPECT_EQ(g.followers[1].name, "R3");
  expectPose(g.followers[0].target_pose, {168.95, -150.34, 521.36, 96.29, 46.10, -80.19});
  expectPose(g.followers[1].target_pose, {134.22, 377.37, 536.01, 94.60, 28.04, -81.92});
  // The leader pose as docs/reproduction.md recomputes it by FK; the paper prints x = 168.95 (the
  // follower's x, a typo) and rounds the rest slightly differently.
  expectPose(g.leader->tool_pose, {371.36, 30.88, 511.38, 172.85, -78.55, 11.75});
}

TEST(LeaderFollower, Eq31FollowerAnglesReachTheTargetsNearestTheDesiredConfiguration) {
  const Scenario& s = test::paperScenario();
  const SystemGeometry g = computeSystemGeometry(s);
  for (const FollowerSolution& f : g.followers) {
    const ArmSpec& arm = s.arms[static_cast<std::size_t>(s.armIndex(f.name))];
    const ArmModel model = s.robotOf(arm).model();
    ASSERT_FALSE(f.ik.solutions.empty());
    for (const IkSolution& sol : f.ik.solutions) {
      const PoseDifference d = poseDifference(toolPose(model, sol.q), f.target_pose);
      EXPECT_LT(d.position_mm, 1e-9);
      EXPECT_LT(d.rotation_rad, 1e-10);
      EXPECT_LE(jointDistance(f.ik.best().q, arm.q), jointDistance(sol.q, arm.q) + 1e-12);
    }
    // The paper's printed theta_R2 / theta_R3 do not reach the targets (docs/reproduction.md): not asserted.
  }
}

TEST(LeaderFollower, TargetFormulaIsEq30) {
  const Transform base = transformFromPose({610.33, 100, 2.92, 0, 0, -128});
  const Transform leader = transformFromPose({371.36, 30.88, 511.38, 172.85, -78.55, 11.75});
  const Transform contact = transformFromPose({17.36, 22.28, 21.32, 8.27, 5.15, 5.26});
  const Transform target = followerTargetPose(base, leader, contact);
  // Going back: T_B1^B2 * T_B2^P2 * contact = T_B1^P1.
  EXPECT_LT(poseDifference(base * target * contact, leader).position_mm, 1e-9);
}

}  // namespace
}  // namespace mmrel
