// General systems: the structure functions (cut sets, link sets, k-out-of-n) against their
// definitions, the performance function against the structure function, the LP bounds of a general
// system against its exact probability (trivariate normal, m = 3), the scenario field "system", and
// the sampler's count of the general system against counts it must equal.
#include <gtest/gtest.h>

#include <bit>
#include <random>

#include <nlohmann/json.hpp>

#include "mmrel/core/analysis/system_reliability.hpp"
#include "mmrel/core/bounds/bound_methods.hpp"
#include "mmrel/core/bounds/lp_bounds.hpp"
#include "mmrel/core/bounds/system_structure.hpp"
#include "mmrel/core/io/scenario.hpp"
#include "mmrel/core/normal/trivariate_normal.hpp"
#include "mmrel/mc/estimators/sampler.hpp"
#include "mmrel/mc/validation/default_scenario.hpp"
#include "paper_fixture.hpp"
#include "scenario_json.hpp"
#include "test_support.hpp"

namespace mmrel {
namespace {

using nlohmann::json;

SystemStructure cutSets(int n, std::vector<std::vector<int>> sets) {
  return {SystemStructure::Kind::kCutSets, n, std::move(sets), 0};
}
SystemStructure linkSets(int n, std::vector<std::vector<int>> sets) {
  return {SystemStructure::Kind::kLinkSets, n, std::move(sets), 0};
}
SystemStructure kOutOfN(int k, int n) {
  return {SystemStructure::Kind::kKOutOfN, n, {}, k};
}

TEST(SystemStructure, StructureFunctionsFollowTheirDefinitions) {
  const int n = 4;
  const SystemStructure series = cutSets(n, {{0}, {1}, {2}, {3}});
  const SystemStructure parallel = linkSets(n, {{0}, {1}, {2}, {3}});
  const SystemStructure series_as_link = linkSets(n, {{0, 1, 2, 3}});
  const SystemStructure bridge_cuts = cutSets(n, {{0, 1}, {2, 3}, {0, 3}});
  for (std::uint32_t failed = 0; failed < 16; ++failed) {
    const int count = std::popcount(failed);
    EXPECT_EQ(series.failsWhen(failed), count > 0);
    EXPECT_EQ(series_as_link.failsWhen(failed), count > 0);
    EXPECT_EQ(parallel.failsWhen(failed), count == n);
    EXPECT_EQ(kOutOfN(1, n).failsWhen(failed), count == n);  // 1-out-of-n:G is parallel
    EXPECT_EQ(kOutOfN(n, n).failsWhen(failed), count > 0);   // n-out-of-n:G is series
    EXPECT_EQ(kOutOfN(3, n).failsWhen(failed), count >= 2);
    const bool f0 = failed & 1u, f1 = failed & 2u, f2 = failed & 4u, f3 = failed & 8u;
    EXPECT_EQ(bridge_cuts.failsWhen(failed), (f0 && f1) || (f2 && f3) || (f0 && f3)) << failed;
    EXPECT_EQ(SystemStructure::series(n).failsWhen(failed), count > 0);
    EXPECT_EQ(SystemStructure::parallel(n).failsWhen(failed), count == n);
  }
}

TEST(SystemStructure, PerformanceIsNonPositiveExactlyWhenTheSystemFails) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  const std::vector<SystemStructure> systems = {cutSets(5, {{0}, {1, 2}, {3, 4, 0}}),
                                                linkSets(5, {{0, 1}, {2, 3}, {4}}), kOutOfN(1, 5),
                                                kOutOfN(3, 5), kOutOfN(5, 5)};
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<double> g(5);
    std::uint32_t failed = 0;
    for (int c = 0; c < 5; ++c) {
      g[static_cast<std::size_t>(c)] = normal(rng);
      if (g[static_cast<std::size_t>(c)] <= 0.0) failed |= 1u << c;
    }
    for (const SystemStructure& s : systems) EXPECT_EQ(s.performance(g) <= 0.0, s.failsWhen(failed));
  }
}

TEST(SystemStructure, BadStructuresAreClearErrors) {
  test::expectInputError([] { kOutOfN(0, 3).validate(); }, {"k_out_of_n k", "[1, 3]", "0"});
  test::expectInputError([] { cutSets(3, {{0}, {}}).validate(); }, {"cut_sets[1]", "empty"});
  test::expectInputError([] { linkSets(3, {{0, 5}}).validate(); }, {"link_sets[0]", "5"});
}

// Three correlated components: the exact failure probability of "0, or 1 and 2" and of 2-out-of-3
// from the trivariate normal; every LP bound contains it, lp3 equals it, and the bounds nest.
TEST(SystemStructure, LpBoundsOfGeneralSystemsContainTheExactValueAndLp3IsExact) {
  Eigen::Vector3d beta(2.6, 2.9, 3.1);
  Eigen::Matrix3d rho;
  rho << 1.0, 0.5, 0.3, 0.5, 1.0, 0.7, 0.3, 0.7, 1.0;
  const ComponentProbabilities p = normalComponentProbabilities(beta, rho);
  const TripleProbabilities triples = normalTripleProbabilities(beta, rho);
  const double p123 = trivariateNormalCdf(-beta[0], -beta[1], -beta[2], rho(0, 1), rho(0, 2), rho(1, 2));
  struct Case {
    SystemStructure structure;
    double exact;
  };
  const std::vector<Case> cases = {
      {cutSets(3, {{0}, {1, 2}}), p.pf[0] + p.pf_pair(1, 2) - p123},
      {kOutOfN(2, 3), p.pf_pair(0, 1) + p.pf_pair(0, 2) + p.pf_pair(1, 2) - 2.0 * p123},
      {linkSets(3, {{0, 1}, {0, 2}}), p.pf[0] + p.pf_pair(1, 2) - p123},  // = 0 and (1 or 2) work
  };
  for (const Case& c : cases) {
    const Interval first = lpBoundsMarginalsOnly(p, c.structure).bounds;
    const Interval second = lpBounds(p, c.structure).bounds;
    const Interval third = lpBounds(p, c.structure, &triples).bounds;
    EXPECT_TRUE(second.contains(c.exact)) << c.structure.kindName();
    EXPECT_LE(first.lower, second.lower + 1e-15);
    EXPECT_GE(first.upper, second.upper - 1e-15);
    EXPECT_LT(second.length(), first.length());
    EXPECT_NEAR(third.lower, c.exact, 1e-9 * c.exact);
    EXPECT_NEAR(third.upper, c.exact, 1e-9 * c.exact);
  }
}

TEST(SystemStructure, MarginalsOnlyLpOfASeriesSystemIsTheFirstOrderWideBounds) {
  const Eigen::VectorXd beta = Eigen::VectorXd::LinSpaced(5, 2.0, 3.0);
  const ComponentProbabilities p = normalComponentProbabilities(beta, commonCorrelation(5, 0.4));
  const Interval series = lpBoundsMarginalsOnly(p, SystemStructure::series(5)).bounds;
  EXPECT_NEAR(series.lower, p.pf.maxCoeff(), 1e-14);
  EXPECT_NEAR(series.upper, p.pf.sum(), 1e-14);
  const Interval parallel = lpBoundsMarginalsOnly(p, SystemStructure::parallel(5)).bounds;
  EXPECT_NEAR(parallel.lower, 0.0, 1e-15);
  EXPECT_NEAR(parallel.upper, p.pf.minCoeff(), 1e-14);
}

json paperJson() {
  return json::parse(defaultScenarioText());
}

void expectRejected(const json& j, const std::string& path, const std::string& value) {
  test::expectInputError([&] { parseScenario(j.dump(), "test.json"); }, {"test.json", path, value});
}

TEST(SystemStructure, ScenarioField) {
  json j = paperJson();
  j["system"] = {{"name", "R1, or R2 and R3"}, {"cut_sets", {{"R1"}, {"R2", "R3"}}}};
  Scenario s = parseScenario(j.dump());
  ASSERT_TRUE(s.system.has_value());
  EXPECT_EQ(s.system->name, "R1, or R2 and R3");
  EXPECT_EQ(s.system->kind, SystemKind::kGeneral);
  const ComponentId r1{0}, r2{1}, r3{2}, r2_follower{1, ComponentRole::kFollower},
      r3_follower{2, ComponentRole::kFollower};
  EXPECT_EQ(s.system->components, (std::vector<ComponentId>{r1, r2, r3}));
  EXPECT_EQ(s.componentName(s.system->components[2]), "R3");
  EXPECT_EQ(s.system->structure.sets, (std::vector<std::vector<int>>{{0}, {1, 2}}));
  EXPECT_FALSE(s.system->allFollowers());

  j["system"] = {{"k_out_of_n", {{"k", 1}, {"of", {"R3'", "R2'"}}}}};
  s = parseScenario(j.dump());
  EXPECT_TRUE(s.system->allFollowers());
  EXPECT_EQ(s.system->structure.kind, SystemStructure::Kind::kKOutOfN);
  EXPECT_EQ(s.system->components, (std::vector<ComponentId>{r3_follower, r2_follower}));
  EXPECT_EQ(s.componentName(s.system->components[0]), "R3'");

  j["system"] = {{"k_out_of_n", {{"k", 2}}}};  // default: every arm
  EXPECT_EQ(parseScenario(j.dump()).system->structure.components, 3);

  // An arm and a follower in one system, even an arm and its own follower (R2 at two configurations).
  j["system"] = {{"link_sets", json::array({json::array({"R1", "R2'"}), json::array({"R2", "R2'"})})}};
  s = parseScenario(j.dump());
  EXPECT_TRUE(s.system->mixesRoles());
  EXPECT_FALSE(s.system->allFollowers());
  EXPECT_EQ(s.system->components, (std::vector<ComponentId>{r1, r2_follower, r2}));
  EXPECT_EQ(s.componentName(s.system->components[1]), "R2'");
  j["system"] = {{"cut_sets", json::array({json::array({"R1", "R9"})})}};
  expectRejected(j, "/system/cut_sets/0/1", "\"R9\"");
  j["system"] = {{"cut_sets", json::array({json::array({"R1", "R1"})})}};
  expectRejected(j, "/system/cut_sets/0/1", "duplicate");
  j["system"] = {{"cut_sets", {{"R1'"}}}};
  expectRejected(j, "/system/cut_sets/0/0", "leader");
  j["system"] = {{"k_out_of_n", {{"k", 2.5}}}};
  expectRejected(j, "/system/k_out_of_n/k", "2.5");
  j["system"] = {{"cut_sets", {{"R1"}}}, {"link_sets", {{"R1"}}}};
  expectRejected(j, "/system", "exactly one of");
  j["system"] = {{"cut_sets", json::array()}};
  expectRejected(j, "/system/cut_sets", "at least one");
  j["system"] = {{"cut_set", {{"R1"}}}};
  expectRejected(j, "/system/cut_set", "unknown field");
  j = paperJson();
  j.erase("leader");
  j.erase("contacts");
  j["system"] = {{"cut_sets", {{"R2'"}}}};
  expectRejected(j, "/system/cut_sets/0/0", "needs a /leader");
}

TEST(SystemStructure, AnalysisOfTheScenarioSystemMatchesTheDirectLp) {
  json j = paperJson();
  j["system"] = {{"cut_sets", {{"R1"}, {"R2", "R3"}}}};
  const Scenario s = parseScenario(j.dump());
  const SystemGeometry geometry = computeSystemGeometry(s);
  const SystemReliability r = analyzeSystemReliability(s, geometry);
  ASSERT_NE(r.find(SystemKind::kGeneral), nullptr);
  const SystemAnalysis& g = *r.find(SystemKind::kGeneral);
  const SystemAnalysis& series = *r.find(SystemKind::kSeries);
  ASSERT_EQ(g.methods.size(), 3u);
  EXPECT_EQ(g.methods[0].method, BoundMethod::kFirstOrder);
  EXPECT_EQ(g.methods[1].method, BoundMethod::kLp);
  EXPECT_EQ(g.methods[2].method, BoundMethod::kLp3);
  const ComponentProbabilities& p = series.probabilities;
  const Eigen::Vector3d beta(series.components[0].reliability.fosm.beta,
                             series.components[1].reliability.fosm.beta,
                             series.components[2].reliability.fosm.beta);
  const double exact =
      p.pf[0] + p.pf_pair(1, 2) -
      trivariateNormalCdf(-beta[0], -beta[1], -beta[2], series.rho(0, 1), series.rho(0, 2), series.rho(1, 2));
  EXPECT_NEAR(g.methods[2].interval.lower, exact, 1e-9);
  EXPECT_NEAR(g.methods[2].interval.upper, exact, 1e-9);
  EXPECT_TRUE(g.methods[1].interval.contains(exact));
}

}  // namespace

namespace mc {
namespace {

// The sampler's general-system count equals the series count for singleton cut sets, the parallel
// count for 1-out-of-n over the followers, and 2-out-of-3 agrees with the independent-arm formula
// from the sampled marginals (the arms are sampled independently) within 5 standard errors.
TEST(SystemStructure, SamplerCountsTheGeneralSystem) {
  json j = json::parse(defaultScenarioText());
  VerificationSystem v;
  SamplerSummary r;
  auto run = [&](const json& system) {
    j["system"] = system;
    const Scenario s = parseScenario(j.dump());
    v = makeVerificationSystem(s, computeSystemGeometry(s));
    SamplerOptions o;
    RunControl o_run;
    o.samples = 1u << 20;
    o_run.seed = 5;
    r = runSampler(v, o, o_run);
  };
  // The estimate of the system of that kind (VerificationSystem::systems and the summary's systems
  // share their order).
  auto estimateOf = [&](SystemKind kind) -> const Estimate& {
    return r.system(static_cast<std::size_t>(v.find(kind) - v.systems.data()));
  };
  auto failures = [&](SystemKind kind) { return estimateOf(kind).failures; };
  run({{"cut_sets", {{"R1"}, {"R2"}, {"R3"}}}});
  ASSERT_NE(v.find(SystemKind::kGeneral), nullptr);
  EXPECT_EQ(failures(SystemKind::kGeneral), failures(SystemKind::kSeries));
  run({{"k_out_of_n", {{"k", 1}, {"of", {"R2'", "R3'"}}}}});
  EXPECT_EQ(failures(SystemKind::kGeneral), failures(SystemKind::kParallel));
  run({{"k_out_of_n", {{"k", 2}}}});
  const double p1 = r.component(0).p, p2 = r.component(1).p, p3 = r.component(2).p;
  const double expected = p1 * p2 + p1 * p3 + p2 * p3 - 2.0 * p1 * p2 * p3;
  const Estimate& general = estimateOf(SystemKind::kGeneral);
  EXPECT_NEAR(general.p, expected, 5.0 * general.standard_error);
  EXPECT_GT(general.failures, failures(SystemKind::kParallel));
}

}  // namespace
}  // namespace mc
}  // namespace mmrel

namespace mmrel {
namespace {

TEST(SystemStructure, MinimalCutSets) {
  const SystemStructure two_of_three = {SystemStructure::Kind::kKOutOfN, 3, {}, 2};
  EXPECT_EQ(two_of_three.minimalCutSets(), (std::vector<std::vector<int>>{{0, 1}, {0, 2}, {1, 2}}));
  const SystemStructure links = {SystemStructure::Kind::kLinkSets, 3, {{0, 1}, {0, 2}}, 0};
  EXPECT_EQ(links.minimalCutSets(), (std::vector<std::vector<int>>{{0}, {1, 2}}));
  const SystemStructure redundant = {SystemStructure::Kind::kCutSets, 3, {{0, 1}, {0}, {1, 2, 0}}, 0};
  EXPECT_EQ(redundant.minimalCutSets(), (std::vector<std::vector<int>>{{0}}));
}

// Regressions of the hostile-input findings (issue "Hardening"): each failed, crashed or hung
// before its fix.
using test::inputErrorOf;

// 17 arms in series: "system: minimal cut sets need n <= 16" although the scenario has no system.
TEST(SystemStructure, MinimalCutSetsOfCutSetStructuresNeedNoEnumeration) {
  const std::vector<std::vector<int>> series = SystemStructure::series(17).minimalCutSets();
  ASSERT_EQ(series.size(), 17u);
  for (int i = 0; i < 17; ++i) EXPECT_EQ(series[static_cast<std::size_t>(i)], std::vector<int>{i});
  EXPECT_EQ(SystemStructure::parallel(40).minimalCutSets().size(), 1u);
  // The same sets in the same order as the enumeration of the failure states, for small n.
  const SystemStructure s = SystemStructure::cutSets(6, {{4, 1}, {0, 2, 5}, {1, 4, 3}, {2}, {5, 0}, {3, 5}});
  std::vector<std::vector<int>> enumerated;
  std::vector<std::uint32_t> states;
  for (std::uint32_t failed = 1; failed < 64; ++failed) {
    bool minimal = s.failsWhen(failed);
    for (int c = 0; c < 6 && minimal; ++c)
      if ((failed >> c) & 1u) minimal = !s.failsWhen(failed & ~(1u << c));
    if (minimal) states.push_back(failed);
  }
  std::stable_sort(states.begin(), states.end(),
                   [](std::uint32_t a, std::uint32_t b) { return std::popcount(a) < std::popcount(b); });
  for (std::uint32_t m : states) {
    enumerated.emplace_back();
    for (int c = 0; c < 6; ++c)
      if ((m >> c) & 1u) enumerated.back().push_back(c);
  }
  EXPECT_EQ(s.minimalCutSets(), enumerated);
  const std::string error = inputErrorOf([] { SystemStructure::kOutOfN(3, 17).minimalCutSets(); });
  EXPECT_NE(error.find("n <= 16, got 17"), std::string::npos) << error;
}

}  // namespace
}  // namespace mmrel
