// Crude sampling of the cell as built (mc/estimators/cell_sampler.hpp): where the physical mismatch
// is exactly Gaussian (a sensed leader whose sensor's noise is the only error: m_i is that noise) the
// estimates match the exact probability within 4 standard errors; the counts are the same bits on 1
// and 2 threads; on the three example cells the first-order model holds the sampled values; bad
// requests are errors naming them.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "cell_fixture.hpp"
#include "mmrel/core/cell/cell_first_order.hpp"
#include "mmrel/core/first_order/arm_reliability.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/io/scenario.hpp"
#include "mmrel/mc/estimators/cell_sampler.hpp"

namespace mmrel::mc {
namespace {

using Cell = test::CellOf;

// The paper's cell with exact calibrations and no arm errors; the sensor's noise sigma per axis.
nlohmann::json sensorOnly(double sigma) {
  nlohmann::json j = test::cellScenarioJson();
  j["robots"]["six-axis"] = test::quietRobot(j);
  j["cell"] = {{"leader", {{"sensed", {{"sigma", sigma}}}}}};
  j = test::withExactCalibrations(j);
  return j;
}

// The example cells at the paper's sigmas: every follower's and the pair's sampled probability lies
// within 4 standard errors of the first-order model's (its linearization error, measured at 2e6 samples
// in docs/reliability-model.md, is below 3e-4, a fifth of one standard error here). And each example
// shows what it was made for: the far block's touches drive most of the mismatch, and the sensed
// leader leaves the leader almost nothing (its link deviations still act at its touches).
TEST(CellSampler, TheExampleCellsModelHoldsTheirSampledValues) {
  constexpr std::uint64_t kSamples = 30000;
  for (const std::string name : {"cell-paper", "cell-far-touches", "cell-sensed-leader"}) {
    Cell cell(test::cellScenarioJson(name));
    const double delta = cell.scenario.delta;
    const CellFirstOrderModel model = cellFirstOrderModel(cell.model, delta);
    const CellSampleSummary s = sampleCell(cell.model, delta, kSamples, 0.95, RunControl::of(21, 2));
    auto expectWithin4Se = [&](const Estimate& e, double p, const std::string& what) {
      EXPECT_LE(std::abs(e.p - p), 4.0 * std::sqrt(p * (1.0 - p) / kSamples))
          << name << " " << what << ": sampled " << e.p << ", model " << p;
    };
    ASSERT_EQ(s.followers.size(), 2u) << name;
    for (std::size_t f = 0; f < 2; ++f)
      expectWithin4Se(s.followers[f], model.followers[f].linear_exact.pf, "follower " + std::to_string(f));
    expectWithin4Se(s.pairs[0], model.pair_pf(0, 1), "pair");
    for (const CellVarianceShare& share : model.shares) {
      double touches = 0.0;
      for (const auto& [frames, part] : share.touches) touches += part;
      if (name == "cell-far-touches") {
        EXPECT_GT(touches, 0.6);
      } else if (name == "cell-sensed-leader") {
        EXPECT_LT(share.leader, 0.02);
      } else {
        EXPECT_GT(share.leader, 0.2);
      }
    }
  }
}

TEST(CellSampler, AGaussianMismatchGivesTheExactProbabilityWithinFourStandardErrors) {
  Cell cell(sensorOnly(1.5));
  const double delta = cell.scenario.delta;
  // m_i is the sensor's noise for both followers: P(|N(0, 1.5^2 I)| > 2.5) for each, their pair and all.
  const double exact = errorNormExceedance(Eigen::Vector3d::Constant(1.5 * 1.5), delta);
  constexpr std::uint64_t kSamples = 20000;
  const CellSampleSummary s = sampleCell(cell.model, delta, kSamples, 0.95, RunControl::of(3, 2));
  ASSERT_EQ(s.followers.size(), 2u);
  ASSERT_EQ(s.pairs.size(), 1u);
  const double se = std::sqrt(exact * (1.0 - exact) / kSamples);
  for (const Estimate& e : {s.followers[0], s.followers[1], s.pairs[0], s.parallel}) {
    EXPECT_EQ(e.samples, kSamples);
    EXPECT_LE(std::abs(e.p - exact), 4.0 * se) << "estimate " << e.p << ", exact " << exact;
    EXPECT_LE(e.interval.lower, e.p);
    EXPECT_GE(e.interval.upper, e.p);
  }
  EXPECT_EQ(s.followers[0].failures, s.parallel.failures);  // the same noise for both
}

TEST(CellSampler, AnyThreadCountGivesTheSameCounts) {
  Cell cell(test::cellScenarioJson());
  const CellSampleSummary one = sampleCell(cell.model, 8.0, 3000, 0.95, RunControl::of(5, 1));
  const CellSampleSummary two = sampleCell(cell.model, 8.0, 3000, 0.95, RunControl::of(5, 2));
  for (std::size_t i = 0; i < 2; ++i) EXPECT_EQ(one.followers[i].failures, two.followers[i].failures);
  EXPECT_EQ(one.pairs[0].failures, two.pairs[0].failures);
  EXPECT_EQ(one.newton_steps, two.newton_steps);
  EXPECT_GT(one.followers[0].failures, 0u);
  EXPECT_LT(one.followers[0].failures, 3000u);
  const CellSampleSummary other = sampleCell(cell.model, 8.0, 3000, 0.95, RunControl::of(6, 2));
  EXPECT_NE(other.followers[0].failures, one.followers[0].failures);  // the seed matters
}

TEST(CellSampler, BadRequestsAreErrorsNamingThem) {
  Cell cell(test::cellScenarioJson());
  EXPECT_NE(test::inputErrorOf([&] {
              sampleCell(cell.model, 2.5, 0, 0.95, RunControl::of(1, 1));
            }).find("samples: must be >= 1"),
            std::string::npos);
  EXPECT_NE(test::inputErrorOf([&] {
              sampleCell(cell.model, 2.5, 10, 1.0, RunControl::of(1, 1));
            }).find("confidence: must lie in (0, 1), got 1"),
            std::string::npos);
}

}  // namespace
}  // namespace mmrel::mc
