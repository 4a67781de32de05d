#include <gtest/gtest.h>

#include <array>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/kinematics/ik.hpp"
#include "paper_fixture.hpp"

namespace mmrel {
namespace {

using test::paperArm;

TEST(InverseKinematics, PaperArmHasClosedForm) {
  EXPECT_TRUE(hasClosedFormIk(paperArm()));
}

// FK(IK(T)) = T for thousands of random reachable poses, every branch: the pose comes from a random
// configuration, so each of the 8 branches is the generating one for about 1/8 of the trials.
TEST(InverseKinematics, ClosedFormReachesEveryRandomPoseOnEveryBranch) {
  const ArmModel model = paperArm();
  std::mt19937_64 rng(2024);
  std::array<int, 8> generating_branch{};
  int eight_solutions = 0;
  const int trials = 3000;
  for (int trial = 0; trial < trials; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(rng, 6);
    const Transform target = toolPose(model, q);
    const std::vector<IkSolution> solutions = closedFormIk(model, target);
    ASSERT_FALSE(solutions.empty()) << "trial " << trial;
    ASSERT_LE(solutions.size(), 8u);
    if (solutions.size() == 8) ++eight_solutions;
    int match = -1;
    for (std::size_t k = 0; k < solutions.size(); ++k) {
      const Transform reached = toolPose(model, solutions[k].q);
      const PoseDifference d = poseDifference(reached, target);
      EXPECT_LT(d.position_mm, 1e-9) << "trial " << trial << " solution " << k;
      EXPECT_LT(d.rotation_rad, 1e-10) << "trial " << trial << " solution " << k;
      if (jointDistance(solutions[k].q, q) < 1e-6) match = static_cast<int>(k);
    }
    ASSERT_GE(match, 0) << "the generating configuration is not among the solutions, trial " << trial;
    if (solutions.size() == 8) ++generating_branch[static_cast<std::size_t>(match)];
  }
  // Poses near the reach limit lose a shoulder branch; most keep all eight.
  EXPECT_GT(eight_solutions, trials * 3 / 4);
  for (int b = 0; b < 8; ++b) EXPECT_GT(generating_branch[b], trials / 16) << "branch " << b;
}

// The eight solutions of a pose are eight different branches (shoulder, elbow, wrist), and a branch
// names the same solution after a small move of the pose.
TEST(InverseKinematics, EverySolutionOfAPoseIsItsOwnBranch) {
  const ArmModel model = paperArm();
  std::mt19937_64 rng(7);
  int poses = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(rng, 6);
    const std::vector<IkSolution> solutions = closedFormIk(model, toolPose(model, q));
    if (solutions.size() != 8) continue;
    ++poses;
    std::vector<IkBranch> branches;
    for (const IkSolution& s : solutions) {
      const IkBranch b = ikBranchOf(model, s.q);
      for (const IkBranch& other : branches) EXPECT_FALSE(b == other) << "trial " << trial;
      branches.push_back(b);
    }
    Eigen::VectorXd moved = q;
    moved.array() += 1e-4;
    if (std::abs(std::sin(q[4] + model.link(4).offset)) > 1e-2) {
      EXPECT_EQ(ikBranchOf(model, moved), ikBranchOf(model, q)) << "trial " << trial;
    }
  }
  EXPECT_GT(poses, 100);
}

TEST(InverseKinematics, NearestSolutionIsChosen) {
  const ArmModel model = paperArm();
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(rng, 6);
    Eigen::VectorXd reference = q;
    reference.array() += 0.05;
    const IkResult r = inverseKinematics(model, toolPose(model, q), reference);
    EXPECT_LT(jointDistance(r.best().q, q), 1e-6);
    for (const IkSolution& s : r.solutions) {
      EXPECT_LE(jointDistance(r.best().q, reference), jointDistance(s.q, reference) + 1e-12);
    }
    // Reported angles are shifted by multiples of 2 pi to lie nearest the reference.
    EXPECT_LE((r.best().q - reference).cwiseAbs().maxCoeff(), kPi);
  }
}

TEST(InverseKinematics, WristSingularityStillSolves) {
  const ArmModel model = paperArm();
  // theta_5 = q_5 + 90 deg = 0: axes 4 and 6 align.
  const Eigen::VectorXd q = test::degrees({10, 20, 30, 40, -90, 60});
  const Transform target = toolPose(model, q);
  const IkResult r = inverseKinematics(model, target, q);
  const PoseDifference d = poseDifference(toolPose(model, r.best().q), target);
  EXPECT_LT(d.position_mm, 1e-9);
  EXPECT_LT(d.rotation_rad, 1e-10);
}

TEST(InverseKinematics, UnreachablePoseIsAnErrorNotANan) {
  const ArmModel model = paperArm();
  Transform far = Transform::Identity();
  far.translation() = Eigen::Vector3d(3000, 0, 500);
  EXPECT_TRUE(closedFormIk(model, far).empty());
  EXPECT_THROW(inverseKinematics(model, far, Eigen::VectorXd::Zero(6)), UnreachablePoseError);
}

// An arm without a spherical wrist (a_5 != 0) goes to the damped-least-squares solver.
ArmModel offsetWristArm() {
  std::vector<DhLink> links = paperArm().links();
  links[4].a = 30.0;
  return ArmModel(links, transformFromPose({0, 0, 20, 0, 0, 0}));
}

TEST(InverseKinematics, NumericalSolverForOtherArms) {
  const ArmModel model = offsetWristArm();
  ASSERT_FALSE(hasClosedFormIk(model));
  std::mt19937_64 rng(99);
  IkOptions options;
  options.extra_starts = 4;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(rng, 6);
    const Transform target = toolPose(model, q);
    Eigen::VectorXd reference = q;
    reference.array() += 0.2;
    const IkResult r = inverseKinematics(model, target, reference, options);
    EXPECT_EQ(r.method, IkMethod::kNumerical);
    const PoseDifference d = poseDifference(toolPose(model, r.best().q), target);
    EXPECT_LT(d.position_mm, 1e-9) << trial;
    EXPECT_LT(d.rotation_rad, 1e-10) << trial;
  }
  Transform far = Transform::Identity();
  far.translation() = Eigen::Vector3d(0, 4000, 0);
  EXPECT_THROW(inverseKinematics(model, far, Eigen::VectorXd::Zero(6), options), UnreachablePoseError);
}

TEST(InverseKinematics, BadInput) {
  const ArmModel model = paperArm();
  EXPECT_THROW(inverseKinematics(model, Transform::Identity(), Eigen::VectorXd::Zero(3)), InputError);
  Transform nan_pose = Transform::Identity();
  nan_pose.translation().x() = NAN;
  EXPECT_THROW(inverseKinematics(model, nan_pose, Eigen::VectorXd::Zero(6)), InputError);
}

}  // namespace
}  // namespace mmrel
