// The limit state of a figure in the joint standard-normal space of its arms: its blocks, the exact
// nonlinear g of each component (one-joint arms: eps = 2 L |sin(zeta / 2)|), the structure's
// performance function, and the coupled space.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

#include "mmrel/mc/engine/system.hpp"
#include "mmrel/mc/engine/system_limit_state.hpp"
#include "one_joint_arm.hpp"
#include "test_support.hpp"

namespace mmrel::mc {
namespace {

// A limit state refers to its system: one made from a temporary system would dangle, so that does
// not compile.
static_assert(!std::is_constructible_v<SystemLimitState, VerificationSystem&&, const System&>);
static_assert(!std::is_constructible_v<SystemLimitState, const VerificationSystem&&, const System&>);
static_assert(std::is_constructible_v<SystemLimitState, const VerificationSystem&, const System&>);

constexpr double kSigmaA = 0.004, kSigmaB = 0.007;  // rad

// g = delta - 2 L |sin(sigma u / 2)| of a one-joint arm (delta = 10 mm).
double oneJointG(double length, double sigma, double u) {
  return 10.0 - 2.0 * length * std::fabs(std::sin(0.5 * sigma * u));
}

TEST(SystemLimitState, ComponentsAreTheExactOneJointErrors) {
  const VerificationSystem s = test::twoOneJointArms(kSigmaA, kSigmaB);
  const SystemLimitState series(s, *figureNamed(s, "series"));
  ASSERT_EQ(series.dimension(), 2);  // one active input per arm, no shared block
  ASSERT_EQ(series.blocks().size(), 2u);
  EXPECT_EQ(series.sharedSize(), 0);
  auto workspace = series.makeWorkspace();
  for (const auto& [ua, ub] :
       std::vector<std::pair<double, double>>{{0, 0}, {1.5, -2}, {-4, 3}, {2.5, 2.5}}) {
    const std::vector<double> u = {ua, ub};
    std::vector<double> g(2);
    series.componentValues(u, *workspace, g);
    EXPECT_NEAR(g[0], oneJointG(500.0, kSigmaA, ua), 1e-9) << ua;
    EXPECT_NEAR(g[1], oneJointG(300.0, kSigmaB, ub), 1e-9) << ub;
    // Series: it fails when either fails, so its g is the smaller one.
    EXPECT_DOUBLE_EQ(series.value(u, *workspace), std::min(g[0], g[1]));
  }
}

TEST(SystemLimitState, TheParallelFigureFailsWhenEveryFollowerFails) {
  const VerificationSystem s = test::twoOneJointArms(kSigmaA, kSigmaB);
  const SystemLimitState parallel(s, *figureNamed(s, "parallel"));
  ASSERT_EQ(parallel.minimalCutSets().size(), 1u);
  EXPECT_EQ(parallel.minimalCutSets()[0], (std::vector<int>{0, 1}));
  auto workspace = parallel.makeWorkspace();
  // A fails beyond |u| = 2 asin(0.01) / 0.004 = 5.0, B beyond 2 asin(1 / 60) / 0.007 = 4.76.
  const std::vector<double> only_a = {6.0, 0.0}, both = {6.0, -6.0};
  EXPECT_LE(oneJointG(500.0, kSigmaA, 6.0), 0.0);
  EXPECT_LE(oneJointG(300.0, kSigmaB, -6.0), 0.0);
  EXPECT_GT(parallel.value(only_a, *workspace), 0.0);
  EXPECT_LE(parallel.value(both, *workspace), 0.0);
  std::vector<double> g(2);
  parallel.componentValues(both, *workspace, g);
  EXPECT_DOUBLE_EQ(parallel.value(both, *workspace), std::max(g[0], g[1]));
}

TEST(SystemLimitState, CoupledArmsShareABlock) {
  const double c = 0.36;
  const VerificationSystem s = test::twoOneJointArms(kSigmaA, kSigmaB, c);
  const SystemLimitState series(s, *figureNamed(s, "series"));
  ASSERT_EQ(series.dimension(), 3);  // two private coordinates and one shared
  EXPECT_EQ(series.sharedSize(), 1);
  EXPECT_DOUBLE_EQ(series.coupling(), c);
  auto workspace = series.makeWorkspace();
  std::vector<double> u(3, 0.0);
  u[static_cast<std::size_t>(series.blocks()[0].offset)] = 1.0;
  u[static_cast<std::size_t>(series.blocks()[1].offset)] = -2.0;
  u[static_cast<std::size_t>(series.sharedOffset())] = 0.5;
  for (int block = 0; block < 2; ++block) {
    std::vector<double> input(1);
    series.armInputs(u, block, input);
    const double own = block == 0 ? 1.0 : -2.0;
    EXPECT_NEAR(input[0], std::sqrt(1.0 - c) * own + std::sqrt(c) * 0.5, 1e-15) << block;
  }
  std::vector<double> g(2);
  series.componentValues(u, *workspace, g);
  EXPECT_NEAR(g[0], oneJointG(500.0, kSigmaA, 0.8 * 1.0 + 0.6 * 0.5), 1e-9);
  EXPECT_NEAR(g[1], oneJointG(300.0, kSigmaB, 0.8 * -2.0 + 0.6 * 0.5), 1e-9);
}

TEST(SystemLimitState, AComponentWithoutRandomInputsIsRefused) {
  VerificationSystem s = test::twoOneJointArms(kSigmaA, kSigmaB);
  s.arms[0].random.sigma_clearance.setZero();
  test::expectInputError([&] { SystemLimitState(s, *figureNamed(s, "series")); }, {"random input"});
}

}  // namespace
}  // namespace mmrel::mc
