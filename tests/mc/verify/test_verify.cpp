// verify() as a library call: an interrupt check stops every estimator at a block boundary with
// Interrupted, and the report keeps none of the caller's callbacks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <climits>
#include "mmrel/core/base/error.hpp"
#include "mmrel/core/io/scenario.hpp"
#include "mmrel/mc/validation/default_scenario.hpp"
#include "mmrel/mc/verify/sensitivity.hpp"
#include "mmrel/mc/verify/verify.hpp"
#include "scenario_json.hpp"
#include "test_support.hpp"

namespace mmrel::mc {
namespace {

Scenario clearanceScenario() {
  return loadScenarioFile(std::string(MMREL_SOURCE_DIR) + "/examples/clearance-0.05.json");
}

TEST(Verify, AnInterruptStopsCrudeSamplingAtABlockBoundary) {
  VerifyOptions o;
  RunControl run;
  o.estimator = Estimator::kCrude;
  o.setSamples(1ull << 40);  // hours of sampling if the interrupt were ignored
  run.threads = 2;
  int polls = 0;
  run.interrupted = [&] { return ++polls == 3; };
  EXPECT_THROW(verify(defaultScenario(), o, run), Interrupted);
  EXPECT_EQ(polls, 3);
}

TEST(Verify, AnInterruptStopsImportanceSamplingAndSubsetSimulation) {
  for (Estimator estimator : {Estimator::kImportanceSampling, Estimator::kSubsetSimulation}) {
    VerifyOptions o;
    RunControl o_run;
    o.estimator = estimator;
    o.setSamples(4'000'000);
    o.setTargetCov(0.0);  // run to the sample limit unless interrupted
    int polls = 0;
    o_run.interrupted = [&] { return ++polls == 2; };
    EXPECT_THROW(verify(clearanceScenario(), o, o_run), Interrupted) << toString(estimator);
    EXPECT_EQ(polls, 2) << toString(estimator);
  }
}

TEST(Verify, RareEventProgressCountsFigures) {
  VerifyOptions o;
  RunControl o_run;
  o.estimator = Estimator::kImportanceSampling;
  o.setSamples(20000);
  std::vector<SamplerProgress> calls;
  o_run.progress = [&](const SamplerProgress& p) { calls.push_back(p); };
  const VerificationReport report = verify(clearanceScenario(), o, o_run);
  ASSERT_EQ(calls.size(), report.figures.size());
  for (std::size_t k = 0; k < calls.size(); ++k) {
    EXPECT_EQ(calls[k].samples_done, k + 1);
    EXPECT_EQ(calls[k].samples_planned, report.figures.size());
    EXPECT_STREQ(calls[k].unit, "figures");
  }
  EXPECT_LE(calls.back().seconds, report.rare_seconds);
}

// is / subset: the series and parallel bounds from the run's own marginals (the model's copula), their
// confidence intervals carried into the bounds.
TEST(Verify, RareEventRunsCheckBoundsRestingOnTheirOwnMarginals) {
  VerifyOptions o;
  RunControl o_run;
  o.estimator = Estimator::kImportanceSampling;
  o.setSamples(20000);
  o_run.threads = 2;
  const VerificationReport report = verify(clearanceScenario(), o, o_run);
  for (const char* name : {"series", "parallel"}) {
    const FigureVerification* f = report.figure(name);
    ASSERT_NE(f, nullptr);
    double member_low = 0.0, member_high = 1.0;  // max of the members' CI lower ends, min of the upper ends
    for (const ComponentId& c : f->figure.components)
      for (const FigureVerification& g : report.figures)
        if (g.figure.kind == SystemKind::kComponent && g.figure.components[0] == c) {
          member_low = std::max(member_low, g.estimate.interval.lower);
          member_high = std::min(member_high, g.estimate.interval.upper);
        }
    int count = 0;
    for (const AnalyticCheck& c : f->checks) {
      if (c.basis != CheckBasis::kEstimate) continue;
      ++count;
      EXPECT_LE(c.value.lower, c.value.upper) << name << " " << c.name();
      // A union is at least each member; an intersection at most each.
      if (f->figure.kind == SystemKind::kSeries) {
        EXPECT_GE(c.value.lower, member_low * (1 - 1e-12)) << c.name();
      } else {
        EXPECT_LE(c.value.upper, member_high * (1 + 1e-12)) << c.name();
      }
      EXPECT_EQ(c.verdict, verdictOf(f->estimate, c.value));
      EXPECT_EQ(c.label(), std::string("estimate ") + c.name());
    }
    EXPECT_EQ(count, f->figure.kind == SystemKind::kSeries ? 4 : 3) << name;  // lp3 needs three components
  }
}

// The check: importance sampling's score-function dPf/dsigma against the analytic (linear-exact)
// ones within 4 standard errors, at 0.05 deg where the linearization is accurate (R1: linear-exact
// 4.41e-5 against a sampled 4.36e-5), for the inputs that drive R1 (elasticity above 0.5).
TEST(Verify, SampledSensitivitiesAgreeWithTheAnalyticOnes) {
  VerifyOptions o;
  RunControl run;
  o.estimator = Estimator::kImportanceSampling;
  run.threads = 2;
  const VerificationReport report = verify(clearanceScenario(), o, run);
  const FigureVerification* r1 = report.figure("R1");
  ASSERT_NE(r1, nullptr);
  ASSERT_NE(r1->estimate.importance(), nullptr);
  const std::vector<InputSensitivity>& analytic =
      report.analytic.find(SystemKind::kSeries)->components[0].sensitivities;
  int compared = 0;
  EXPECT_FALSE(r1->estimate.sensitivities.empty());
  for (const SampledSensitivity& s : r1->estimate.sensitivities) {
    for (const InputSensitivity& a : analytic) {
      if (a.input != s.input || std::abs(a.elasticity) < 0.5) continue;
      ++compared;
      EXPECT_NEAR(s.dpf_dsigma, a.dpf_dsigma, 4.0 * s.standard_error) << a.name;
      EXPECT_LT(s.standard_error, 0.25 * std::abs(a.dpf_dsigma)) << a.name << ": the sample must resolve it";
    }
  }
  EXPECT_GE(compared, 4);
}

// The same from crude sampling's own samples (the batched kernel sums each failing sample's scores):
// 2^24 samples see about 740 failures of R1 (4.4e-5), which resolve the inputs that drive it.
TEST(Verify, CrudeSampledSensitivitiesAgreeWithTheAnalyticOnes) {
  VerifyOptions o;
  RunControl run;
  o.estimator = Estimator::kCrude;
  o.setSamples(1u << 24);
  run.seed = 21;
  run.threads = 2;
  o.crude.sampled_sensitivities = true;
  const VerificationReport report = verify(clearanceScenario(), o, run);
  const FigureVerification* r1 = report.figure("R1");
  ASSERT_NE(r1, nullptr);
  ASSERT_GT(r1->estimate.failures, 500u);
  const std::vector<InputSensitivity>& analytic =
      report.analytic.find(SystemKind::kSeries)->components[0].sensitivities;
  ASSERT_EQ(r1->estimate.sensitivities.size(),
            analytic.size());  // every active input of R1, in stacked order
  int compared = 0;
  for (std::size_t k = 0; k < analytic.size(); ++k) {
    const SampledSensitivity& s = r1->estimate.sensitivities[k];
    EXPECT_EQ(s.input, analytic[k].input);
    if (std::abs(analytic[k].elasticity) < 0.5) continue;
    ++compared;
    EXPECT_NEAR(s.dpf_dsigma, analytic[k].dpf_dsigma, 4.0 * s.standard_error) << analytic[k].name;
    EXPECT_LT(s.standard_error, 0.25 * std::abs(analytic[k].dpf_dsigma)) << analytic[k].name;
  }
  EXPECT_GE(compared, 4);
  // The system figures carry them too, over every arm's inputs; by default (off), nobody does.
  const FigureVerification* series = report.figure("series");
  ASSERT_NE(series, nullptr);
  EXPECT_EQ(series->estimate.sensitivities.size(), 3 * analytic.size());
  o.crude.sampled_sensitivities = false;
  o.setSamples(1u << 16);
  for (const FigureVerification& f : verify(clearanceScenario(), o, run).figures)
    EXPECT_TRUE(f.estimate.sensitivities.empty()) << f.figure.name;
}

// mmrel sensitivity's library call: the component tables gain the run's sampled estimates, by input;
// subset simulation, which has none, is refused by name.
TEST(Verify, TheSensitivityReportCarriesTheSampledEstimates) {
  SensitivityOptions o;
  VerifyOptions& v = o.sample.emplace();
  v.estimator = Estimator::kCrude;
  v.setSamples(1u << 18);
  const RunControl run = RunControl::of(4, 2);
  const SensitivityReport report = analyzeSensitivity(defaultScenario(), o, run);
  ASSERT_EQ(report.estimator, Estimator::kCrude);
  v.crude.sampled_sensitivities = true;
  const VerificationReport direct = verify(defaultScenario(), v, run);
  const FigureVerification* r2 = direct.figure("R2");
  ASSERT_NE(r2, nullptr);
  const ComponentSensitivity& c = report.components[1];
  EXPECT_EQ(c.name, "R2");
  ASSERT_TRUE(c.estimate.has_value());
  EXPECT_EQ(c.estimate->p, r2->estimate.p);
  for (const RankedInput& input : c.inputs) {
    ASSERT_TRUE(input.sampled.has_value()) << input.analytic.name;
    EXPECT_EQ(input.sampled->input, input.analytic.input);
    bool found = false;
    for (const SampledSensitivity& s : r2->estimate.sensitivities)
      if (s.input == input.analytic.input) {
        found = true;
        EXPECT_EQ(s.dpf_dsigma, input.sampled->dpf_dsigma);
      }
    EXPECT_TRUE(found) << input.analytic.name;
  }
  EXPECT_EQ(report.figures.size(), direct.figures.size() - report.components.size());
  for (const FigureSensitivity& f : report.figures)
    for (std::size_t k = 1; k < f.inputs.size(); ++k)
      EXPECT_GE(std::abs(f.inputs[k - 1].elasticity), std::abs(f.inputs[k].elasticity)) << f.name;
  v.estimator = Estimator::kSubsetSimulation;
  test::expectInputError([&] { analyzeSensitivity(defaultScenario(), o); }, {"sample.estimator", "subset"});
}

// One arm at two configurations in one system (R2 and its own follower R2'): the first-order model
// joins them through their shared inputs, so the model's P(both fail) is far above the product of the
// marginals and agrees with a sample of the system within 4 standard errors and the model's error (at
// 0.05 deg the linearization is accurate); the paper's rho between them is their errors' correlation.
TEST(Verify, AnArmAndItsOwnFollowerInOneSystemAreJoinedByTheirSharedInputs) {
  std::ifstream in(std::string(MMREL_SOURCE_DIR) + "/examples/clearance-0.05.json");
  nlohmann::json j = nlohmann::json::parse(in);
  j["system"] = {{"name", "R2 at both configurations"}, {"k_out_of_n", {{"k", 1}, {"of", {"R2", "R2'"}}}}};
  const Scenario scenario = parseScenario(j.dump());
  VerifyOptions o;
  RunControl run;
  o.estimator = Estimator::kCrude;
  o.setSamples(1u << 24);
  run.seed = 8;
  run.threads = 2;
  const VerificationReport report = verify(scenario, o, run);
  const SystemAnalysis* general = report.analytic.find(SystemKind::kGeneral);
  ASSERT_NE(general, nullptr);
  ASSERT_TRUE(general->system.mixesRoles());
  const SystemAnalysis& own = *general;
  ASSERT_EQ(own.components.size(), 2u);
  EXPECT_EQ(own.components[0].component.id.arm, own.components[1].component.id.arm);
  const ComponentProbabilities& p = own.model.probabilities;
  EXPECT_GT(p.pf_pair(0, 1), 10.0 * p.pf[0] * p.pf[1]);
  EXPECT_GT(own.rho(0, 1), 0.3);
  EXPECT_LT(own.rho(0, 1), 1.0);
  const FigureVerification* system = report.figure("R2 at both configurations");
  ASSERT_NE(system, nullptr);
  ASSERT_GT(system->estimate.failures, 300u);
  const AnalyticCheck* lp = system->check("lp", CheckBasis::kFirstOrderModel);
  ASSERT_NE(lp, nullptr);
  EXPECT_NEAR(lp->value.lower, lp->value.upper, 1e-12 + 1e-9 * lp->value.upper);  // two components: exact
  EXPECT_NEAR(system->estimate.p, lp->value.lower, 4.0 * system->estimate.standard_error + lp->error);
  EXPECT_NE(lp->verdict, Verdict::kOutside);
}

// The caller's hooks are RunControl's, which no report holds; the report records the seed and the
// threads it was given, and the hooks were called.
TEST(Verify, TheReportRecordsTheRunControlItWasGiven) {
  VerifyOptions o;
  RunControl run;
  o.estimator = Estimator::kCrude;
  o.setSamples(1u << 18);
  run.seed = 5;
  run.threads = 1;
  int polls = 0, progress_calls = 0;
  run.interrupted = [&] { return ++polls < 0; };
  run.progress = [&](const SamplerProgress&) { ++progress_calls; };
  const VerificationReport report = verify(defaultScenario(), o, run);
  EXPECT_GE(polls, 1);
  EXPECT_GE(progress_calls, 1);
  EXPECT_EQ(report.seed, 5u);
  EXPECT_EQ(report.threads, 1);
  ASSERT_TRUE(report.crude.has_value());
  EXPECT_EQ(report.crude->seed, 5u);
  EXPECT_EQ(report.crude->threads_given, 1);
  EXPECT_EQ(report.crude->threads_used, 1);
}

// Regressions of the hostile-input findings (issue "Hardening"): each failed, crashed or hung
// before its fix.
using nlohmann::json;
using test::paperScenarioJson;
using test::scenarioFrom;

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

// Issue 33: a DH offset of 1e308 deg (reduced to [-180, 180], a pose where FORM's search cannot follow
// the exact limit state) left form.pf_multi null; a value FORM could not give always comes with a note.
TEST(Verify, AFormValueThatIsNotANumberComesWithANote) {
  nlohmann::json j = test::paperScenarioJson();
  j["robots"]["six-axis"]["dh"][1]["offset"] = 1e308;
  VerifyOptions o;
  o.analytic_only = true;
  const VerificationReport report = verify(test::scenarioFrom(j), o, RunControl::of(1, 1));
  int missing = 0;
  for (const ComponentFormAnalysis& f : report.forms) {
    if (std::isfinite(f.form.form.pf_multi)) continue;
    ++missing;
    EXPECT_FALSE(f.form.form.note.empty()) << "arm " << f.component.arm;
  }
  EXPECT_GE(missing, 1) << "the case no longer reaches the path it tests";
}

// A cell's report carries the cell as built: its first-order model, and unless analytic_only its
// sampled figures with the model's verdicts; a note says that the other figures are the idealized
// cell's. Without `cell`, neither.
TEST(Verify, ACellScenarioReportsTheCellAsBuilt) {
  nlohmann::json j = test::cellScenarioJson();
  VerifyOptions o;
  o.setSamples(20000);
  o.cell.samples = 4000;
  auto cellNotes = [](const VerificationReport& report) {
    return std::count_if(report.notes.begin(), report.notes.end(),
                         [](const std::string& n) { return n.rfind("cell: ", 0) == 0; });
  };
  const VerificationReport report = verify(test::scenarioFrom(j), o, RunControl::of(1, 2));
  ASSERT_TRUE(report.cell);
  ASSERT_TRUE(report.cell->sampled);
  EXPECT_EQ(report.cell->sampled->samples, 4000u);
  // Two followers, their pair and the parallel figure, each sampled and checked against the model.
  ASSERT_EQ(report.cell->figures.size(), 4u);
  for (const FigureVerification& f : report.cell->figures) {
    EXPECT_TRUE(f.sampled);
    EXPECT_EQ(f.estimate.samples, 4000u);
    ASSERT_FALSE(f.checks.empty());
    EXPECT_EQ(f.checks.front().basis, CheckBasis::kFirstOrderModel);
    EXPECT_TRUE(std::isfinite(f.checks.front().p_value));
  }
  EXPECT_EQ(report.cell->parallel().figure.kind, SystemKind::kParallel);
  EXPECT_EQ(report.cell->follower(0).figure.name, "R2'");
  EXPECT_EQ(report.cell->figures[2].figure.name, "P(R2' R3')");
  EXPECT_EQ(report.cell->parallel().figure.name, "parallel");
  EXPECT_GE(report.cell->parallel().checks.size(), 6u);  // its value and the model's bounds
  EXPECT_EQ(cellNotes(report), 1);
  o.analytic_only = true;
  const VerificationReport analytic = verify(test::scenarioFrom(j), o, RunControl::of(1, 2));
  ASSERT_TRUE(analytic.cell);
  EXPECT_FALSE(analytic.cell->sampled);
  EXPECT_EQ(analytic.cell->model.followers.size(), 2u);
  j.erase("cell");
  const VerificationReport idealized = verify(test::scenarioFrom(j), o, RunControl::of(1, 2));
  EXPECT_FALSE(idealized.cell);
  EXPECT_EQ(cellNotes(idealized), 0);
  o.cell.samples = 0;
  EXPECT_NE(test::inputErrorOf([&] {
              verify(test::scenarioFrom(j), o, RunControl::of(1, 2));
            }).find("cell.samples"),
            std::string::npos);
}

TEST(Verify, SeventeenArmsInSeries) {
  mc::VerifyOptions o;
  o.estimator = mc::Estimator::kCrude;
  o.setSamples(20000);
  const mc::VerificationReport r = mc::verify(scenarioFrom(repeatedSeries(17)), o);
  ASSERT_NE(r.figure("series"), nullptr);
  EXPECT_EQ(r.figure("series")->figure.components.size(), 17u);
}

// The confidence holds for the whole report: every sampled figure's interval is at Sidak's level over
// the figures that carry a decidable check, its checks are decided at it, and the summary counts them.
// --per-check-confidence (multiple_testing none) leaves each interval at the confidence itself. The
// counts of the crude run are the same either way: only the intervals and verdicts move.
TEST(Verify, TheConfidenceIsFamilyWiseOverTheCheckedIntervals) {
  VerifyOptions o;
  o.estimator = Estimator::kCrude;
  o.setSamples(200000);
  const VerificationReport family = verify(defaultScenario(), o, RunControl::of(1, 2));
  const MultipleTestingSummary& m = family.multiple_testing;
  EXPECT_EQ(m.method, MultipleTesting::kSidak);
  EXPECT_EQ(m.confidence, 0.95);
  EXPECT_EQ(m.intervals,
            family.figures.size());  // R1-R3, their pairs, series; R2', R3', their pair, parallel
  EXPECT_EQ(m.intervals, 11u);
  EXPECT_NEAR(std::pow(m.per_check_confidence, 11.0), 0.95, 1e-14);
  std::size_t checks = 0, counted = 0;
  for (const FigureVerification& f : family.figures) {
    EXPECT_EQ(f.estimate.confidence, m.per_check_confidence) << f.figure.name;
    const Interval exact = clopperPearson(f.estimate.failures, f.estimate.samples, m.per_check_confidence);
    EXPECT_EQ(f.estimate.interval.lower, exact.lower) << f.figure.name;
    for (const AnalyticCheck& c : f.checks) {
      checks += std::isfinite(c.p_value);
      EXPECT_EQ(c.verdict, verdictOf(f.estimate, c.value, c.error)) << f.figure.name << " " << c.label();
    }
  }
  for (const auto& basis : m.verdicts)
    for (std::size_t n : basis) counted += n;
  EXPECT_EQ(m.checks, checks);
  EXPECT_EQ(counted, checks);
  EXPECT_GT(m.count(CheckBasis::kPaper, Verdict::kOutside), 0u);  // FOSM and Eq. 28 with rho 0.8

  o.multiple_testing = MultipleTesting::kNone;
  const VerificationReport each = verify(defaultScenario(), o, RunControl::of(1, 2));
  EXPECT_EQ(each.multiple_testing.per_check_confidence, 0.95);
  EXPECT_EQ(each.multiple_testing.intervals, 11u);
  ASSERT_EQ(each.figures.size(), family.figures.size());
  for (std::size_t i = 0; i < each.figures.size(); ++i) {
    const Estimate &a = each.figures[i].estimate, &b = family.figures[i].estimate;
    EXPECT_EQ(a.failures, b.failures);
    EXPECT_EQ(a.confidence, 0.95);
    EXPECT_LE(b.interval.lower, a.interval.lower);  // the family's intervals are the wider
    EXPECT_GE(b.interval.upper, a.interval.upper);
  }
  // A report without samples has no family.
  o.analytic_only = true;
  const VerificationReport analytic = verify(defaultScenario(), o, RunControl::of(1, 2));
  EXPECT_EQ(analytic.multiple_testing.intervals, 0u);
  EXPECT_EQ(analytic.multiple_testing.checks, 0u);
}

// The verdicts' own calibration. Under --sampled-model linear every linear-exact value and every value
// of the first-order model is exact (up to its stated error, which the verdicts allow for), so an
// `outside` among them is false. Over 200 seeds of the default scenario (11 checked intervals, 2e4
// samples each) the fraction of reports with any false `outside` stays at or below 1 - confidence
// within 3 binomial standard errors; with per-check confidence it is far above that.
TEST(Verify, TheFamilyWiseConfidenceBoundsTheFalseOutsidesOfAReport) {
  constexpr int kSeeds = 200;
  const double alpha = 0.05, se = std::sqrt(alpha * (1.0 - alpha) / kSeeds);
  auto falseOutside = [](const VerificationReport& r) {
    for (const FigureVerification& f : r.figures)
      for (const AnalyticCheck& c : f.checks)
        if ((c.method == CheckMethod::kLinearExact || c.basis == CheckBasis::kFirstOrderModel) &&
            c.verdict == Verdict::kOutside)
          return true;
    return false;
  };
  VerifyOptions o;
  o.estimator = Estimator::kCrude;
  o.sampled_model = SampledModel::kLinear;
  o.setSamples(20000);
  VerifyOptions each = o;
  each.multiple_testing = MultipleTesting::kNone;
  int family_wise = 0, per_check = 0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    family_wise +=
        falseOutside(verify(defaultScenario(), o, RunControl::of(static_cast<std::uint64_t>(seed), 2)));
    per_check +=
        falseOutside(verify(defaultScenario(), each, RunControl::of(static_cast<std::uint64_t>(seed), 2)));
  }
  const double family_rate = double(family_wise) / kSeeds, per_check_rate = double(per_check) / kSeeds;
  EXPECT_LE(family_rate, alpha + 3.0 * se) << family_wise << " of " << kSeeds;
  EXPECT_GT(per_check_rate, alpha + 3.0 * se) << per_check << " of " << kSeeds;
  std::printf("reports with a false outside: family-wise %d of %d, per check %d of %d\n", family_wise, kSeeds,
              per_check, kSeeds);
}

// --threads above 65536 crashed inside TBB with is and subset; the workers are capped by the machine.
TEST(Verify, AnyThreadCountGivesTheOneThreadNumbers) {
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
}  // namespace mmrel::mc
