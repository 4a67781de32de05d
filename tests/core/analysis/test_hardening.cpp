// Regressions of the hostile-input findings (issue "Hardening"): each test failed, crashed or hung
// before its fix. Command-line findings are in test_cli.cpp.
#include <gtest/gtest.h>

#include <bit>
#include <climits>
#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmrel/core/analysis/system_reliability.hpp"
#include "mmrel/core/base/error.hpp"
#include "mmrel/core/bounds/bound_methods.hpp"
#include "mmrel/core/bounds/lp_bounds.hpp"
#include "mmrel/core/bounds/system_bounds.hpp"
#include "mmrel/core/bounds/system_structure.hpp"
#include "mmrel/core/first_order/arm_reliability.hpp"
#include "mmrel/core/form/arm_limit_state.hpp"
#include "mmrel/core/io/scenario.hpp"
#include "mmrel/core/kinematics/pose.hpp"
#include "mmrel/core/normal/bivariate_normal.hpp"
#include "mmrel/core/normal/normal.hpp"
#include "mmrel/core/normal/trivariate_normal.hpp"
#include "mmrel/mc/estimators/estimate.hpp"
#include "mmrel/mc/io/report_json.hpp"
#include "mmrel/mc/validation/default_scenario.hpp"
#include "mmrel/mc/verify/verify.hpp"

namespace mmrel {
namespace {

using nlohmann::json;

json paperScenarioJson() {
  std::ifstream in(std::string(MMREL_SOURCE_DIR) + "/examples/paper-section-4.json");
  return json::parse(in);
}

Scenario scenarioFrom(const json& j) {
  return parseScenario(j.dump(), "test");
}

// The paper's arms repeated n times as a series system (no calibration, no leader).
json repeatedSeries(int n) {
  json j = paperScenarioJson();
  for (const char* key : {"calibration", "leader", "contacts"}) j.erase(key);
  const json arms = j["arms"];
  j["arms"] = json::array();
  for (int i = 0; i < n; ++i) {
    json arm = arms[static_cast<std::size_t>(i % 3)];
    std::string name = "A";  // appended: GCC 12 warns falsely (-Wrestrict) on "A" + std::string&&
    name += std::to_string(i);
    arm["name"] = name;
    j["arms"].push_back(arm);
  }
  return j;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// 13 components of probability about 0.85 (the paper's arms, repeated): GLPK's primal simplex stalled
// in one warm-started solve for over 100 s.
TEST(Hardening, LpBoundsOfThirteenLikelyFailuresFinish) {
  const double paper[] = {-1.030749, -1.014256, -0.400992};
  Eigen::VectorXd beta(13);
  for (int i = 0; i < 13; ++i) beta[i] = paper[i % 3];
  const ComponentProbabilities p = normalComponentProbabilities(beta, commonCorrelation(13, 0.8));
  const LpBoundsResult lp = lpBounds(p, SystemStructure::series(13));
  const SeriesBounds classic = seriesBounds(p);
  // The LP bounds are the narrowest the pairs allow: within Ditlevsen's best-order interval.
  EXPECT_GE(lp.bounds.lower, classic.narrow_best_order.lower - 1e-12);
  EXPECT_LE(lp.bounds.upper, classic.narrow_best_order.upper + 1e-12);
  EXPECT_LE(lp.bounds.lower, lp.bounds.upper);
}

// Found by fuzz_bounds: 8 components of probability 1/2 (beta 0) at rho 0.8 with triples took minutes
// in GLPK's rational simplex, whose numbers grow without end on these degenerate masters. Past its
// iteration limit the floating-point optimum stands, and the result says it is not confirmed.
TEST(Hardening, LpBoundsOnDegenerateDataFinishUnconfirmed) {
  const int m = 8;
  const Eigen::VectorXd beta = Eigen::VectorXd::Zero(m);
  const Eigen::MatrixXd rho = commonCorrelation(m, 0.8);
  const ComponentProbabilities p = normalComponentProbabilities(beta, rho);
  const TripleProbabilities triples = normalTripleProbabilities(beta, rho);
  const LpBoundsResult lp3 = lpBounds(p, SystemStructure::series(m), &triples);
  EXPECT_FALSE(lp3.exact);
  const LpBoundsResult lp = lpBounds(p, SystemStructure::series(m));
  // Triples only narrow the interval; both lie within Ditlevsen's.
  EXPECT_GE(lp3.bounds.lower, lp.bounds.lower - 1e-9);
  EXPECT_LE(lp3.bounds.upper, lp.bounds.upper + 1e-9);
  const SeriesBounds classic = seriesBounds(p);
  EXPECT_GE(lp.bounds.lower, classic.narrow_best_order.lower - 1e-9);
  EXPECT_LE(lp.bounds.upper, classic.narrow_best_order.upper + 1e-9);
  // Ordinary data are still confirmed exactly.
  const ComponentProbabilities ordinary =
      normalComponentProbabilities(Eigen::Vector3d(2.8, 3.0, 3.2), commonCorrelation(3, 0.8));
  EXPECT_TRUE(lpBounds(ordinary, SystemStructure::series(3)).exact);
}

// m = 400: the best-order search took 31 s (m^4 per round); it now ends at a budget of pair terms.
TEST(Hardening, BestOrderSearchEndsAtItsBudget) {
  const int m = 400;
  Eigen::VectorXd beta(m);
  for (int i = 0; i < m; ++i) beta[i] = 2.0 + 1.5 * ((i * 7919) % m) / m;
  const ComponentProbabilities p = normalComponentProbabilities(beta, commonCorrelation(m, 0.8));
  const DitlevsenOrdering best = ditlevsenBestOrder(p);
  EXPECT_TRUE(best.stopped_at_budget);
  EXPECT_FALSE(best.exhaustive);
  const SeriesBounds s = seriesBounds(p);
  EXPECT_TRUE(s.best_order_stopped_at_budget);
  // The search only improves on its start, the order of decreasing P_i.
  EXPECT_GE(s.narrow_best_order.lower, s.narrow_decreasing_pf.lower);
  EXPECT_LE(s.narrow_best_order.upper, s.narrow_decreasing_pf.upper);
  // A small system never reaches it.
  const ComponentProbabilities small =
      normalComponentProbabilities(beta.head(12), commonCorrelation(12, 0.8));
  EXPECT_FALSE(ditlevsenBestOrder(small).stopped_at_budget);
}

TEST(Hardening, BoundsRefuseMoreComponentsThanTheLimit) {
  const Eigen::Index m = kMaxBoundsComponents + 1;
  const std::string error = errorOf([&] {
    computeBounds(Eigen::VectorXd::Constant(m, 3.0), commonCorrelation(static_cast<int>(m), 0.5), {});
  });
  EXPECT_NE(error.find("2001 components"), std::string::npos) << error;
  EXPECT_NE(error.find("the limit is 2000"), std::string::npos) << error;
}

// 17 arms in series: "system: minimal cut sets need n <= 16" although the scenario has no system.
TEST(Hardening, MinimalCutSetsOfCutSetStructuresNeedNoEnumeration) {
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
  const std::string error = errorOf([] { SystemStructure::kOutOfN(3, 17).minimalCutSets(); });
  EXPECT_NE(error.find("n <= 16, got 17"), std::string::npos) << error;
}

TEST(Hardening, SeventeenArmsInSeriesVerify) {
  mc::VerifyOptions o;
  o.estimator = mc::Estimator::kCrude;
  o.setSamples(20000);
  const mc::VerificationReport r = mc::verify(scenarioFrom(repeatedSeries(17)), o);
  ASSERT_NE(r.figure("series"), nullptr);
  EXPECT_EQ(r.figure("series")->figure.components.size(), 17u);
}

// rho = 1e-310 (denormal) made the trivariate integrand's features overflow: "normalCdf: x must not
// be NaN". A negligible correlation gives the product of the marginals.
TEST(Hardening, TrivariateNormalWithDenormalCorrelations) {
  const double product = normalCdf(-1.0) * normalCdf(-2.0) * normalCdf(-3.0);
  for (double rho : {1e-310, -1e-310, 1e-300, 1e-100, -1e-30, 1e-21}) {
    EXPECT_NEAR(trivariateNormalCdf(-1.0, -2.0, -3.0, rho, rho, rho) / product, 1.0, 1e-13) << rho;
    EXPECT_NEAR(trivariateNormalCdf(-1.0, -2.0, -3.0, 0.5, rho, rho) /
                    (bivariateNormalCdf(-1.0, -2.0, 0.5) * normalCdf(-3.0)),
                1.0, 1e-12)
        << rho;
  }
  EXPECT_NO_THROW(computeBounds(Eigen::Vector3d(1, 2, 3), commonCorrelation(3, 1e-310), BoundsMethods::kAll));
}

// delta = 1e155: delta^2 overflows, and the chi-square tail of inf was inf * 0 = NaN, clipped to Pf = 1.
TEST(Hardening, LinearExactAtAnOverflowingDelta) {
  const Eigen::Vector3d eigenvalues(1.0, 2.0, 5.0);
  for (double delta : {1e155, 1e200, 1e308}) {
    EXPECT_EQ(errorNormExceedance(eigenvalues, delta), 0.0) << delta;
    EXPECT_EQ(errorNormExceedanceCylindrical(eigenvalues, delta), 0.0) << delta;
  }
  json j = paperScenarioJson();
  j["delta"] = 1e155;
  const mc::VerificationReport r = mc::verify(scenarioFrom(j), [] {
    mc::VerifyOptions o;
    o.analytic_only = true;
    return o;
  }());
  for (const ComponentReliability& arm : r.analytic.find(SystemKind::kSeries)->components) {
    EXPECT_EQ(arm.reliability.linear_exact.pf, 0.0) << arm.component.id.arm;
    EXPECT_EQ(arm.reliability.fosm.pf, 0.0) << arm.component.id.arm;
  }
}

// A FORM analysis without a design point says why (the JSON had null values and no note).
TEST(Hardening, FormWithoutADesignPointSaysWhy) {
  const Scenario s = defaultScenario();
  const RobotSpec& robot = s.robotOf(s.arms[0]);
  const ArmModel model = robot.model();
  for (const auto& [delta, reason] : std::vector<std::pair<double, std::string>>{
           {1e155, "Phi(-|u|) underflows: Pf is 0"}, {1e-300, "delta is far below the error's spread"}}) {
    const ArmFormAnalysis a = analyzeArmForm(model, robot.random, s.arms[0].q, delta);
    ASSERT_TRUE(a.form.design_points.empty()) << delta;
    EXPECT_TRUE(std::isnan(a.form.pf_single));
    EXPECT_NE(a.form.note.find("no search converged"), std::string::npos) << a.form.note;
    EXPECT_NE(a.form.note.find(reason), std::string::npos) << a.form.note;
    const json form = json::parse(mc::toJson(a.form));
    EXPECT_EQ(form["note"], a.form.note);
  }
}

// The default scenario's multi-point Breitung value of R1 is 1.24: flagged, and no verdict against it.
TEST(Hardening, SormValuesOutsideTheUnitIntervalAreFlagged) {
  const Scenario s = defaultScenario();
  const RobotSpec& robot = s.robotOf(s.arms[0]);
  const ArmModel model = robot.model();
  const FormResult form = analyzeArmForm(model, robot.random, s.arms[0].q, s.delta).form;
  ASSERT_GT(form.sorm_multi_breitung, 1.0);
  EXPECT_EQ(form.sormOutsideUnitInterval(), std::vector<std::string>{"breitung"});
  EXPECT_NE(form.note.find("multi-point SORM outside [0, 1] (breitung)"), std::string::npos) << form.note;
  const json j = json::parse(mc::toJson(form));
  EXPECT_EQ(j["sorm_outside_unit_interval"], json::array({"breitung"}));
  mc::Estimate e = mc::crudeEstimate(900, 1000, 0.95);
  EXPECT_EQ(mc::verdictOf(e, {1.24, 1.24}), mc::Verdict::kUndecided);
  EXPECT_EQ(mc::verdictOf(e, {0.9, 0.9}), mc::Verdict::kInside);
}

// clearance_sigma 90 deg: every sample fails and the weighted mean was 1.00000007.
TEST(Hardening, ImportanceSamplingEstimatesStayProbabilities) {
  json j = paperScenarioJson();
  j["robots"]["six-axis"]["clearance_sigma"] = 90;
  mc::VerifyOptions o;
  mc::RunControl run;
  o.estimator = mc::Estimator::kImportanceSampling;
  o.setSamples(20000);
  run.seed = 1;
  const mc::VerificationReport r = mc::verify(scenarioFrom(j), o, run);
  bool clipped = false;
  for (const mc::FigureVerification& f : r.figures) {
    EXPECT_GE(f.estimate.p, 0.0) << f.figure.name;
    EXPECT_LE(f.estimate.p, 1.0) << f.figure.name;
    EXPECT_LE(f.estimate.interval.upper, 1.0) << f.figure.name;
    const mc::ImportanceDetail* importance = f.estimate.importance();
    ASSERT_NE(importance, nullptr);
    if (importance->clipped_to_unit_interval) {
      clipped = true;
      EXPECT_GT(importance->pf_plain, 1.0);  // the raw mean is kept
    }
  }
  EXPECT_TRUE(clipped);  // seed 1 gives raw means above 1 (R1: 1.00000007)
}

// q + 360e15 deg: the clearances (1e-2 rad) vanished next to the angle and the sampler found no
// failure. Angles are reduced exactly to [-180, 180] on load.
TEST(Hardening, JointAnglesAreReducedExactly) {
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

TEST(Hardening, AbsurdMagnitudesAreErrorsNamingTheField) {
  json j = paperScenarioJson();
  j["robots"]["six-axis"]["sigma"]["a"][1] = 1e200;
  std::string error = errorOf([&] { scenarioFrom(j); });
  EXPECT_NE(error.find("/robots/six-axis/sigma/a/1: expected a magnitude of at most"), std::string::npos)
      << error;
  EXPECT_NE(error.find("1e+200"), std::string::npos) << error;
  j = paperScenarioJson();
  j["robots"]["six-axis"]["dh"][1]["a"] = -2e9;
  error = errorOf([&] { scenarioFrom(j); });
  EXPECT_NE(error.find("/robots/six-axis/dh/1/a"), std::string::npos) << error;
  j = paperScenarioJson();
  j["robots"]["six-axis"]["clearance_sigma"] = 90.5;
  error = errorOf([&] { scenarioFrom(j); });
  EXPECT_NE(error.find("/robots/six-axis/clearance_sigma: expected a magnitude of at most 90 deg"),
            std::string::npos)
      << error;
  // A number beyond a double: the place, not only nlohmann's message.
  std::string text = paperScenarioJson().dump();
  text.replace(text.find("\"delta\":2.5"), 11, "\"delta\":1e999");
  error = errorOf([&] { parseScenario(text, "big.json"); });
  EXPECT_EQ(error, "big.json: /delta: the number 1e999 is beyond the range of a double (about 1.8e308)");
}

// --threads above 65536 crashed inside TBB with is and subset; the workers are capped by the machine.
TEST(Hardening, AnyThreadCountGivesTheOneThreadNumbers) {
  const Scenario s = loadScenarioFile(std::string(MMREL_SOURCE_DIR) + "/examples/clearance-0.05.json");
  for (mc::Estimator estimator : {mc::Estimator::kImportanceSampling, mc::Estimator::kSubsetSimulation}) {
    mc::VerifyOptions o;
    mc::RunControl run;
    o.estimator = estimator;
    o.setSamples(4000);
    run.threads = 1;
    const mc::VerificationReport one = mc::verify(s, o, run);
    run.threads = INT_MAX;
    const mc::VerificationReport many = mc::verify(s, o, run);
    ASSERT_EQ(one.figures.size(), many.figures.size());
    for (std::size_t k = 0; k < one.figures.size(); ++k)
      EXPECT_EQ(one.figures[k].estimate.p, many.figures[k].estimate.p) << mc::toString(estimator);
  }
}

}  // namespace
}  // namespace mmrel
