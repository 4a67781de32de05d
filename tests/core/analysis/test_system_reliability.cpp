// The analytic pipeline on a scenario: its systems addressed by kind, their components by identity,
// the pairs by Eq. 28 and the metrics of Table 5 (Eq. 32, 33) from the systems' own intervals.
#include <gtest/gtest.h>

#include <cmath>

#include "mmrel/core/analysis/system_reliability.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/normal/bivariate_normal.hpp"
#include "mmrel/core/normal/normal.hpp"
#include "paper_fixture.hpp"

namespace mmrel {
namespace {

const SystemReliability& paperReliability() {
  static const SystemReliability r = [] {
    const Scenario& s = test::paperScenario();
    return analyzeSystemReliability(s, computeSystemGeometry(s));
  }();
  return r;
}

constexpr ComponentId kFollowerR2{1, ComponentRole::kFollower}, kFollowerR3{2, ComponentRole::kFollower};

TEST(SystemReliability, SystemsByKindAndComponentsByIdentity) {
  const SystemReliability& r = paperReliability();
  const SystemAnalysis* series = r.find(SystemKind::kSeries);
  const SystemAnalysis* parallel = r.find(SystemKind::kParallel);
  ASSERT_NE(series, nullptr);
  ASSERT_NE(parallel, nullptr);
  EXPECT_EQ(r.find(SystemKind::kGeneral), nullptr);  // the paper's scenario has no general system
  EXPECT_EQ(series->system.components, (std::vector<ComponentId>{{0}, {1}, {2}}));
  EXPECT_EQ(parallel->system.components, (std::vector<ComponentId>{kFollowerR2, kFollowerR3}));
  EXPECT_TRUE(parallel->system.allFollowers());
  // Each analysed component carries its identity, in the system's order.
  for (std::size_t i = 0; i < series->components.size(); ++i)
    EXPECT_EQ(series->components[i].component.id, series->system.components[i]);
  EXPECT_EQ(r.hostOf({0}), series);
  EXPECT_EQ(r.hostOf(kFollowerR3), parallel);
  EXPECT_EQ(series->component(kFollowerR2), nullptr);
  ASSERT_NE(parallel->component(kFollowerR2), nullptr);
  EXPECT_EQ(parallel->component(kFollowerR2)->component.id.arm, 1);
  // A follower is the same arm at its IK configuration, not its desired one.
  EXPECT_NE(parallel->component(kFollowerR2)->component.q, series->component({1})->component.q);
}

TEST(SystemReliability, ComponentsArePhiOfMinusBetaAndPairsAreEq28) {
  for (SystemKind kind : {SystemKind::kSeries, SystemKind::kParallel}) {
    const SystemAnalysis& a = *paperReliability().find(kind);
    const auto beta = [&](int i) { return a.components[static_cast<std::size_t>(i)].reliability.fosm.beta; };
    for (int i = 0; i < static_cast<int>(a.components.size()); ++i)
      EXPECT_DOUBLE_EQ(a.probabilities.pf[i], normalCdf(-beta(i))) << toString(kind) << " " << i;
    ASSERT_EQ(a.pairs.size(), a.components.size() * (a.components.size() - 1) / 2);
    for (const PairFailure& pair : a.pairs) {
      const int i = a.system.positionOf(pair.first), j = a.system.positionOf(pair.second);
      ASSERT_GE(i, 0);
      ASSERT_GE(j, 0);
      EXPECT_DOUBLE_EQ(pair.rho, a.rho(i, j));
      EXPECT_NEAR(pair.pf / bivariateNormalCdf(-beta(i), -beta(j), pair.rho), 1.0, 1e-14);
      EXPECT_DOUBLE_EQ(a.probabilities.pf_pair(i, j), pair.pf);
    }
  }
}

TEST(SystemReliability, MetricsAreTheReductionsOfTheIntervalLengths) {
  const SystemReliability& r = paperReliability();
  ASSERT_TRUE(r.metrics.has_value());  // the scenario has a leader
  const SeriesBounds& series = *r.find(SystemKind::kSeries)->series;
  const ParallelBounds& parallel = *r.find(SystemKind::kParallel)->parallel;
  // Eq. 32: narrow against wide; Eq. 33: parallel against series.
  EXPECT_NEAR(r.metrics->eta_series.full, 100.0 * (1.0 - series.narrow.length() / series.wide.length()),
              1e-10);
  EXPECT_NEAR(r.metrics->eta_parallel.full, 100.0 * (1.0 - parallel.narrow.length() / parallel.wide.length()),
              1e-10);
  EXPECT_NEAR(r.metrics->lambda_wide.full, 100.0 * (1.0 - parallel.wide.length() / series.wide.length()),
              1e-10);
  EXPECT_NEAR(r.metrics->lambda_narrow.full,
              100.0 * (1.0 - parallel.narrow.length() / series.narrow.length()), 1e-10);
}

}  // namespace
}  // namespace mmrel
