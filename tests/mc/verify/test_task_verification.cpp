// A task verified: per-step and first-passage probabilities of arms following trajectories, the
// analytic bounds and the sampled task against closed forms and the single-pose engine.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmrel/core/analysis/system_reliability.hpp"
#include "mmrel/core/analysis/task_reliability.hpp"
#include "mmrel/core/base/error.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/geometry/task_geometry.hpp"
#include "mmrel/core/io/input_file.hpp"
#include "mmrel/core/io/scenario.hpp"
#include "mmrel/core/kinematics/pose.hpp"
#include "mmrel/core/kinematics/trajectory.hpp"
#include "mmrel/core/normal/bivariate_normal.hpp"
#include "mmrel/core/normal/normal.hpp"
#include "mmrel/mc/engine/system.hpp"
#include "mmrel/mc/engine/task.hpp"
#include "mmrel/mc/estimators/sampler.hpp"
#include "mmrel/mc/validation/default_scenario.hpp"
#include "mmrel/mc/verify/verify.hpp"
#include "trajectory_fixture.hpp"

namespace mmrel {
namespace {

using nlohmann::json;
using test::defaultJson;
using test::waypoints;
using test::withTrajectory;

// The task of `s` sampled crudely with 200,000 samples (and a short single-pose run).
mc::VerificationReport verifyCrudely(const Scenario& s) {
  mc::VerifyOptions o;
  o.estimator = mc::Estimator::kCrude;
  o.setSamples(1000);
  o.task.samples = 200'000;
  return mc::verify(s, o);
}

// The interval of `method` in a list of bounds (fails the test if it is missing).
Interval boundOf(const std::vector<NamedInterval>& bounds, BoundMethod method) {
  for (const NamedInterval& n : bounds)
    if (n.method == method) return n.interval;
  ADD_FAILURE() << "no " << toString(method) << " bounds";
  return {0.0, 1.0};
}

// A leader that stands still: every follower holds its single-pose IK configuration at every step, and
// the task is the single-pose system step after step (the parallel task is its parallel system).
TEST(Task, FollowersOfALeaderStandingStillAreTheSinglePoseFollowers) {
  json j = defaultJson();
  const json qa = j["leader"]["q_actual"];
  j["leader"]["trajectory"] = waypoints({qa, qa}, "quintic", 7, 1.0);
  const Scenario s = parseScenario(j.dump());
  const SystemGeometry geometry = computeSystemGeometry(s);
  const TaskGeometry task = computeTaskGeometry(s, geometry);
  ASSERT_EQ(task.followers(), geometry.followers.size());
  for (std::size_t f = 0; f < task.followers(); ++f) {
    const TaskPath& path = task.path(task.arms + f);
    EXPECT_EQ(s.componentName(path.front().id), geometry.followers[f].name + "'");
    for (std::size_t k = 0; k < path.size(); ++k) {
      EXPECT_EQ(path[k].id, path.front().id.atStep(k));
      EXPECT_EQ(path[k].q, geometry.followers[f].ik.best().q);
    }
  }
  mc::SamplerOptions o;
  mc::RunControl run;
  o.samples = 100'000;
  run.seed = 3;
  const mc::SamplerSummary sampled = mc::runSampler(mc::makeTaskSystem(s, task), o, run);
  const mc::VerificationSystem pose = mc::makeVerificationSystem(s, geometry);
  const mc::SamplerSummary single = mc::runSampler(pose, o, run);
  const mc::TaskLayout layout = mc::taskLayout(task);
  const auto parallel = static_cast<std::size_t>(pose.find(SystemKind::kParallel) - pose.systems.data());
  EXPECT_GT(single.tally.system_failures[parallel], 1000u);
  EXPECT_EQ(sampled.tally.system_failures[layout.parallelTask()], single.tally.system_failures[parallel]);
  EXPECT_EQ(sampled.tally.system_failures[layout.parallelAt(6)], single.tally.system_failures[parallel]);
  const TaskReliability a = analyzeTaskReliability(s, task);
  ASSERT_EQ(a.components.size(), s.arms.size() + task.followers());
  EXPECT_TRUE(a.components.back().component.follower());
  const std::vector<NamedInterval>& parallel_passage = a.find(SystemKind::kParallel)->first_passage;
  ASSERT_EQ(parallel_passage.size(), 2u);  // first_order, hunter
  EXPECT_LE(parallel_passage[0].interval.lower, parallel_passage[0].interval.upper);
  // Every step is the single-pose parallel system of independent arms: the hunter bounds close on the
  // product of the followers' Pf.
  ASSERT_EQ(parallel_passage[1].method, BoundMethod::kHunter);
  ASSERT_EQ(s.correlation.input_coupling, 0.0);
  double product = 1.0;
  for (std::size_t f = s.arms.size(); f < a.components.size(); ++f)
    product *= a.components[f].linear_exact[0].pf;
  EXPECT_NEAR(parallel_passage[1].interval.lower, product, 1e-12 * product);
  EXPECT_NEAR(parallel_passage[1].interval.upper, product, 1e-12 * product);
  // Every step's systems are the single-pose ones, by the paper's intervals and by the model's, bit for
  // bit.
  const SystemReliability pose_analysis = analyzeSystemReliability(s, geometry);
  auto same = [](const std::vector<NamedInterval>& x, const std::vector<NamedInterval>& y) {
    ASSERT_EQ(x.size(), y.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      EXPECT_EQ(x[i].method, y[i].method);
      EXPECT_EQ(x[i].interval.lower, y[i].interval.lower) << x[i].name();
      EXPECT_EQ(x[i].interval.upper, y[i].interval.upper) << x[i].name();
    }
  };
  const TaskSystemReliability& series_task = *a.find(SystemKind::kSeries);
  const TaskSystemReliability& parallel_task = *a.find(SystemKind::kParallel);
  const SystemAnalysis& series = *pose_analysis.find(SystemKind::kSeries);
  const SystemAnalysis& parallel_system = *pose_analysis.find(SystemKind::kParallel);
  ASSERT_EQ(series_task.paper_steps.size(), task.t.size());
  ASSERT_EQ(parallel_task.model_steps.size(), task.t.size());
  EXPECT_TRUE(a.step_systems_note.empty());
  for (std::size_t k = 0; k < task.t.size(); ++k) {
    same(series_task.paper_steps[k], series.methods);
    same(series_task.model_steps[k], series.model.methods);
    same(parallel_task.paper_steps[k], parallel_system.methods);
    same(parallel_task.model_steps[k], parallel_system.model.methods);
  }
  EXPECT_FALSE(series.model.methods.empty());
}

// A leader path that moves the object far enough (joint 2 by 60 deg) that a follower's nearest IK solution
// jumps: refused, naming the follower, the time and the joint, rather than sampling a jump the arm cannot
// make.
TEST(Task, AFollowerSwitchingItsIkBranchIsRefusedNamingTheTime) {
  json j = defaultJson();
  json qa = j["leader"]["q_actual"], turned = qa;
  turned[1] = qa[1].get<double>() + 60.0;
  j["leader"]["trajectory"] = waypoints({qa, turned}, "linear", 30, 3.0);
  const Scenario s = parseScenario(j.dump());
  try {
    computeTaskGeometry(s, computeSystemGeometry(s));
    ADD_FAILURE() << "the jump was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("follower \"R2\" at t = 0.1034 s (step 1): joint 4 moves"), std::string::npos)
        << what;
    EXPECT_NE(what.find("switch of IK branch"), std::string::npos) << what;
  }
}

// Joint 1 turns the whole chain about the base z axis, and every error (a1, d1, the clearance of joint
// 1 and everything after it) turns with it: |e| is the same at every q1, so the first passage of an
// arm moving joint 1 alone is its single-step failure, analytically and sample by sample.
// Issue 33: a 5000-step trajectory's analysis takes about 30 s, and showed nothing. verify()'s progress
// hook follows it, from the calling thread, to its total.
TEST(Task, TheAnalysisReportsItsProgressFromTheCallingThread) {
  json q0 = defaultJson()["arms"][0]["q"], q1 = q0;
  q1[1] = q0[1].get<double>() + 10.0;
  const Scenario s = withTrajectory(waypoints({q0, q1}, "quintic", 200, 4.0));
  mc::VerifyOptions o;
  o.analytic_only = true;
  mc::RunControl run = mc::RunControl::of(1, 2);
  const std::thread::id caller = std::this_thread::get_id();
  std::vector<std::uint64_t> done;
  std::uint64_t total = 0;
  bool elsewhere = false;
  run.progress = [&](const mc::SamplerProgress& p) {
    elsewhere = elsewhere || std::this_thread::get_id() != caller;
    EXPECT_STREQ(p.unit, "analysis steps");
    done.push_back(p.samples_done);
    total = p.samples_planned;
  };
  mc::verify(s, o, run);
  EXPECT_FALSE(elsewhere);
  ASSERT_FALSE(done.empty());
  EXPECT_TRUE(std::is_sorted(done.begin(), done.end()));
  EXPECT_EQ(done.back(), total);
  EXPECT_GT(done.size(), 10u);  // 64 units a report
}

TEST(Task, MovingTheBaseJointLeavesTheFailureUnchanged) {
  json q0 = defaultJson()["arms"][0]["q"], q1 = q0;
  q1[0] = q0[0].get<double>() + 120.0;
  const Scenario s = withTrajectory(waypoints({q0, q1}, "quintic", 25, 4.0));
  const TaskReliability a = analyzeTaskReliability(s, computeTaskGeometry(s, computeSystemGeometry(s)));
  const std::vector<ReliabilityIndex>& le = a.components[0].linear_exact;
  for (const ReliabilityIndex& step : le) EXPECT_NEAR(step.pf, le[0].pf, 1e-12 * le[0].pf);
  // No step adds a failure to the one before (the errors only turn), so the hunter bounds of the first
  // passage close on the single-step probability.
  for (double fresh : a.components[0].new_failures) EXPECT_LE(fresh, le[0].pf);
  const NamedInterval& hunter = a.components[0].first_passage.at(1);
  ASSERT_EQ(hunter.method, BoundMethod::kHunter);
  EXPECT_NEAR(hunter.interval.lower, le[0].pf, 1e-12 * le[0].pf);
  EXPECT_NEAR(hunter.interval.upper, le[0].pf, 1e-9 * le[0].pf);
  // Nor does the continuous path cross out: Rice's estimate is the single-step probability too.
  ASSERT_TRUE(a.components[0].outcrossing.applies);
  EXPECT_NEAR(a.components[0].outcrossing.pf, le[0].pf, 1e-6 * le[0].pf);
  mc::VerifyOptions o;
  o.setSamples(1000);
  o.task.samples = 200'000;
  const mc::VerificationReport r = mc::verify(s, o);
  ASSERT_TRUE(r.task);
  const mc::FigureVerification& arm = *r.task->component(ComponentId{0});
  ASSERT_TRUE(arm.sampled);
  EXPECT_GT(arm.steps[0].estimate.failures, 1000u);
  // The same events up to the rounding of |e| in the last bit.
  EXPECT_LE(arm.estimate.failures - arm.steps[0].estimate.failures, 2u);
  for (const mc::FigureVerification& step : arm.steps)
    EXPECT_LE(step.estimate.failures, arm.estimate.failures);
}

// With clearances fixed in time, step k of the task is the single-pose system at that configuration:
// the same seed gives the same failures, bit for bit.
TEST(Task, AStepSamplesLikeTheSinglePoseEngineAtItsConfiguration) {
  const Scenario s = loadScenarioFile(std::string(MMREL_SOURCE_DIR) + "/examples/trajectory-waypoints.json");
  mc::SamplerOptions o;
  mc::RunControl run;
  o.samples = 100'000;
  run.seed = 7;
  run.threads = 2;
  const TaskGeometry geometry = computeTaskGeometry(s, computeSystemGeometry(s));
  const mc::SamplerSummary task = mc::runSampler(mc::makeTaskSystem(s, geometry), o, run);
  const mc::TaskLayout layout = mc::taskLayout(geometry);
  for (std::size_t k : {std::size_t{0}, std::size_t{57}, layout.steps - 1}) {
    Scenario pose = s;
    for (ArmSpec& arm : pose.arms) {
      arm.q = arm.trajectory->q[k];
      arm.trajectory.reset();
    }
    run.threads = 1;  // and for any thread count
    const mc::SamplerSummary single =
        mc::runSampler(mc::makeVerificationSystem(pose, computeSystemGeometry(pose)), o, run);
    for (std::size_t a = 0; a < layout.arms; ++a) {
      EXPECT_EQ(task.tally.component_failures[static_cast<std::size_t>(layout.component(a, k))],
                single.tally.component_failures[a])
          << "arm " << a << " step " << k;
      EXPECT_EQ(task.tally.sum_g[static_cast<std::size_t>(layout.component(a, k))], single.tally.sum_g[a]);
    }
    EXPECT_EQ(task.tally.system_failures[layout.seriesAt(k)], single.tally.system_failures[0]);
  }
}

// The first-order bounds hold every sampled first passage; a union counts at least each of its
// events; refining the grid (201 steps hold the 101 of the coarse one) adds under one standard error.
TEST(Task, FirstPassageBoundsHoldAndRefiningTheGridConverges) {
  const std::string path = std::string(MMREL_SOURCE_DIR) + "/examples/trajectory-waypoints.json";
  json fine = json::parse(readInputFile(path));
  json coarse = fine;
  for (auto& arm : coarse["arms"]) arm["trajectory"]["steps"] = 101;
  mc::VerifyOptions o;
  o.analytic_only = false;
  o.setSamples(1000);
  o.task.samples = 400'000;
  const mc::VerificationReport f = mc::verify(parseScenario(fine.dump()), o);
  const mc::VerificationReport c = mc::verify(parseScenario(coarse.dump()), o);
  ASSERT_TRUE(f.task && c.task);
  const mc::FigureVerification& series = *f.task->find(SystemKind::kSeries);
  for (const mc::FigureVerification* figure :
       {f.task->component(ComponentId{0}), f.task->component(ComponentId{1}),
        f.task->component(ComponentId{2}), &series}) {
    ASSERT_TRUE(figure->sampled);
    for (const mc::AnalyticCheck& check : figure->checks)
      EXPECT_NE(check.verdict, mc::Verdict::kOutside) << figure->figure.name << " " << check.name();
    for (const mc::FigureVerification& step : figure->steps)
      EXPECT_LE(step.estimate.failures, figure->estimate.failures);
  }
  for (int a = 0; a < 3; ++a)
    EXPECT_LE(f.task->component(ComponentId{a})->estimate.failures, series.estimate.failures);
  const std::uint64_t fine_count = series.estimate.failures;
  const std::uint64_t coarse_count = c.task->find(SystemKind::kSeries)->estimate.failures;
  EXPECT_GE(fine_count, coarse_count);  // the same samples, more steps
  EXPECT_LE(static_cast<double>(fine_count - coarse_count), std::sqrt(static_cast<double>(fine_count)));
}

// The shipped transport task: the followers track the leader's path; the parallel task (both
// followers fail at one step) lies within each follower's first passage and holds each step's parallel
// failure, sample by sample, and every bound holds its sampled value.
TEST(Task, TheTransportTaskIsVerifiedAndItsParallelTaskNestsInTheFollowers) {
  const Scenario s = loadScenarioFile(std::string(MMREL_SOURCE_DIR) + "/examples/trajectory-transport.json");
  const mc::VerificationReport r = verifyCrudely(s);
  ASSERT_TRUE(r.task);
  const mc::TaskVerification& task = *r.task;
  const mc::FigureVerification* parallel_task = task.find(SystemKind::kParallel);
  ASSERT_TRUE(parallel_task != nullptr && parallel_task->sampled);
  std::vector<const mc::FigureVerification*> followers, components;
  for (const mc::FigureVerification& figure : task.figures) {
    if (figure.figure.kind != SystemKind::kComponent) continue;
    components.push_back(&figure);
    if (figure.figure.components[0].follower()) followers.push_back(&figure);
  }
  ASSERT_EQ(components.size(), 5u);  // R1, R2, R3, R2', R3'
  ASSERT_EQ(followers.size(), 2u);
  const std::uint64_t parallel = parallel_task->estimate.failures;
  EXPECT_GT(parallel, 10u);
  for (const mc::FigureVerification* f : followers) {
    EXPECT_EQ(f->figure.name.back(), '\'');
    EXPECT_LE(parallel, f->estimate.failures);
  }
  for (const mc::FigureVerification& step : parallel_task->steps) EXPECT_LE(step.estimate.failures, parallel);
  // The other reading (each follower fails at some step) holds the same-step one and lies within each
  // follower's first passage.
  const mc::FigureVerification* each = task.find(SystemKind::kParallel, TaskScope::kEachAtSomeStep);
  ASSERT_TRUE(each != nullptr && each->sampled);
  EXPECT_GE(each->estimate.failures, parallel);
  for (const mc::FigureVerification* f : followers) EXPECT_LE(each->estimate.failures, f->estimate.failures);
  // Every figure (the components, the series and parallel tasks and the other reading): every bound
  // holds its sampled value. Rice's estimate bounds the continuous first passage of the linear model
  // from above, and here the linear model's marginals agree with the sampled ones (the worst steps
  // above): it lies above the sampled first passage, up to the linearization (2 %) and the sample's
  // interval.
  ASSERT_EQ(task.figures.size(), 8u);
  for (const mc::FigureVerification& figure : task.figures) {
    const std::string& name = figure.figure.name;
    for (const mc::AnalyticCheck& check : figure.checks)
      EXPECT_NE(check.verdict, mc::Verdict::kOutside) << name << " " << check.name();
    ASSERT_TRUE(figure.outcrossing && figure.outcrossing->applies)
        << name << ": " << (figure.outcrossing ? figure.outcrossing->reason : "none");
    EXPECT_GE(figure.outcrossing->pf, 0.98 * figure.estimate.interval.lower) << name;
  }
}

// The scenario's general system along a task (any 2 of the 3 arms, R1 moving): at every step the
// sampled system is the single-pose one at that configuration, bit for bit; the system task fails at
// least whenever a step does and at most when the series task does; every bound holds.
TEST(Task, AGeneralSystemAppliesAtEveryStepAndOverTheTask) {
  json j = json::parse(readInputFile(std::string(MMREL_SOURCE_DIR) + "/examples/two-out-of-three.json"));
  j.erase("leader");
  j.erase("contacts");
  json q0 = j["arms"][0]["q"], q1 = q0;
  q1[1] = q0[1].get<double>() + 30.0;
  j["arms"][0]["trajectory"] = waypoints({q0, q1}, "quintic", 21, 2.0);
  const Scenario s = parseScenario(j.dump(), "two-out-of-three task");
  const mc::VerificationReport r = verifyCrudely(s);
  ASSERT_TRUE(r.task && r.task->find(SystemKind::kGeneral) && r.task->find(SystemKind::kGeneral)->sampled);
  const mc::FigureVerification& system = *r.task->find(SystemKind::kGeneral);
  EXPECT_EQ(system.figure.name, "any 2 of 3 arms");
  ASSERT_EQ(system.steps.size(), 21u);
  EXPECT_GT(system.estimate.failures, 1000u);
  for (const mc::FigureVerification& step : system.steps)
    EXPECT_LE(step.estimate.failures, system.estimate.failures);
  EXPECT_LE(system.estimate.failures, r.task->find(SystemKind::kSeries)->estimate.failures);
  for (const mc::AnalyticCheck& check : system.checks) EXPECT_NE(check.verdict, mc::Verdict::kOutside);
  for (const mc::FigureVerification& step : system.steps) EXPECT_EQ(step.figure.scope, TaskScope::kAtStep);
  EXPECT_FALSE(system.steps[0].checks.empty());  // the paper's and the model's LPs at each step
  // Step 20 of the task against the single-pose system there, with the same seed.
  Scenario pose = s;
  pose.arms[0].q = pose.arms[0].trajectory->q.back();
  pose.arms[0].trajectory.reset();
  mc::SamplerOptions so;
  mc::RunControl so_run;
  so.samples = 200'000;
  so_run.seed = r.seed;
  const mc::SamplerSummary single =
      mc::runSampler(mc::makeVerificationSystem(pose, computeSystemGeometry(pose)), so, so_run);
  const mc::SamplerSummary task =
      mc::runSampler(mc::makeTaskSystem(s, computeTaskGeometry(s, computeSystemGeometry(s))), so, so_run);
  const mc::VerificationSystem single_system = mc::makeVerificationSystem(pose, computeSystemGeometry(pose));
  const auto general =
      static_cast<std::size_t>(single_system.find(SystemKind::kGeneral) - single_system.systems.data());
  const mc::TaskLayout layout = mc::taskLayout(r.task->geometry);
  EXPECT_GT(single.tally.system_failures[general], 100u);
  EXPECT_EQ(task.tally.system_failures[layout.generalAt(20)], single.tally.system_failures[general]);
}

// Coupled arms: the model's pairs per step would each be an integral of a second or more, so the task
// leaves the model's per-step intervals (and the systems' hunter bounds of products) out, says so, and
// keeps the paper's; the series task's hunter bound is then the union bound of the arms'.
TEST(Task, CoupledArmsKeepThePapersIntervalsPerStepAndSayWhyNotTheModels) {
  json q0 = defaultJson()["arms"][0]["q"], q1 = q0;
  q1[1] = q0[1].get<double>() + 10.0;
  json correlation = defaultJson()["correlation"];
  correlation["input_coupling"] = 0.5;
  const Scenario s = withTrajectory(waypoints({q0, q1}, "linear", 5, 1.0), {{"correlation", correlation}});
  const TaskReliability a = analyzeTaskReliability(s, computeTaskGeometry(s, computeSystemGeometry(s)));
  const TaskSystemReliability& series = *a.find(SystemKind::kSeries);
  ASSERT_EQ(series.paper_steps.size(), 5u);
  EXPECT_FALSE(series.paper_steps[0].empty());
  EXPECT_TRUE(series.model_steps[0].empty());
  EXPECT_NE(a.step_systems_note.find("coupled arms"), std::string::npos);
  EXPECT_FALSE(series.outcrossing.applies);
  std::vector<double> lows, highs;
  for (std::size_t i = 0; i < s.arms.size(); ++i) {
    lows.push_back(boundOf(a.components[i].first_passage, BoundMethod::kHunter).lower);
    highs.push_back(boundOf(a.components[i].first_passage, BoundMethod::kHunter).upper);
  }
  const Interval hunter = boundOf(series.first_passage, BoundMethod::kHunter);
  EXPECT_EQ(hunter.lower, *std::max_element(lows.begin(), lows.end()));
  EXPECT_EQ(hunter.upper, std::min(1.0, highs[0] + highs[1] + highs[2]));
  // Five steps get every pair's methods (lp too where the pairs, within their numerical error, admit a
  // joint distribution: not for these nearly coincident steps); with the limit below five, the chain.
  EXPECT_GE(a.components[0].first_passage.size(), 4u);
  boundOf(a.components[0].first_passage, BoundMethod::kNarrowBestOrder);
  boundOf(a.components[0].first_passage, BoundMethod::kKounias);
  AnalysisOptions chain;
  chain.max_all_pair_steps = 4;
  const TaskGeometry geometry = computeTaskGeometry(s, computeSystemGeometry(s));
  const TaskReliability c = analyzeTaskReliability(s, geometry, chain);
  ASSERT_EQ(c.components[0].first_passage.size(), 2u);
  EXPECT_EQ(c.components[0].first_passage[1].method, BoundMethod::kHunter);
  chain.max_all_pair_steps = 17;
  try {
    analyzeTaskReliability(s, geometry, chain);
    ADD_FAILURE() << "17 steps of all pairs accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("max_all_pair_steps"), std::string::npos) << e.what();
  }
}

// A one-joint arm whose only randomness is its clearance: |e| = 2 r |sin(zeta / 2)| at any angle, so a
// step fails when |zeta| > c = 2 asin(delta / 2r), with P = 2 Phi(-c / sigma) at every step.
Scenario oneJointArm(const json& time_model, int steps) {
  json j = {{"delta", 3.42},
            {"robots",
             {{"one",
               {{"dh", {{{"a", 100.0}, {"d", 0.0}, {"alpha", 0.0}}}},
                {"sigma", {{"a", 0.0}, {"d", 0.0}}},
                {"clearance_sigma", 1.0}}}}},
            {"arms",
             {{{"name", "J"},
               {"robot", "one"},
               {"q", {0.0}},
               {"trajectory", waypoints({{0.0}, {90.0}}, "linear", steps, static_cast<double>(steps - 1))}}}},
            {"time_model", time_model}};
  return parseScenario(j.dump(), "one-joint");
}

double oneJointStepPf(double* threshold = nullptr) {
  const double c = 2.0 * std::asin(3.42 / 200.0) / (1.0 * kPi / 180.0);  // in units of sigma
  if (threshold != nullptr) *threshold = c;
  return 2.0 * normalCdf(-c);
}

mc::Estimate firstPassageOf(const Scenario& s, std::uint64_t samples) {
  mc::SamplerOptions o;
  mc::RunControl run;
  o.samples = samples;
  run.seed = 17;
  const TaskGeometry task = computeTaskGeometry(s, computeSystemGeometry(s));
  const mc::SamplerSummary r = mc::runSampler(mc::makeTaskSystem(s, task), o, run);
  for (std::size_t k = 0; k < task.t.size(); ++k) {  // every step keeps its marginal
    const mc::Estimate& step = r.component(k);
    EXPECT_NEAR(step.p, oneJointStepPf(), 4.0 * step.standard_error) << "step " << k;
  }
  return r.system(mc::taskLayout(task).firstPassage(0));
}

// A rare first passage (P about 1e-6: the one-joint arm with fixed clearances fails at every step or at
// none) is importance-sampled where the crude run saw too few failures, and agrees with the closed form
// within 4 standard errors.
TEST(Task, ImportanceSamplingVerifiesARareFirstPassage) {
  Scenario s = oneJointArm({{"clearance", "fixed"}}, 10);
  s.delta = 8.55;
  const double c = 2.0 * std::asin(s.delta / 200.0) / (kPi / 180.0), exact = 2.0 * normalCdf(-c);
  ASSERT_LT(exact, 2e-6);
  mc::VerifyOptions o;
  o.estimator = mc::Estimator::kCrude;
  o.setSamples(1000);
  o.task.samples = 100'000;
  o.task.estimator = mc::Estimator::kAuto;
  const mc::VerificationReport r = mc::verify(s, o);
  ASSERT_TRUE(r.task);
  const mc::FigureVerification& arm = *r.task->component(ComponentId{0});
  ASSERT_TRUE(arm.sampled && arm.crude_first_passage);
  EXPECT_LT(arm.crude_first_passage->failures, mc::kMinCrudeTaskFailures);
  EXPECT_EQ(arm.estimate.estimator, mc::Estimator::kImportanceSampling);
  EXPECT_LT(arm.estimate.cov, 0.05);
  EXPECT_NEAR(arm.estimate.p, exact, 4.0 * arm.estimate.standard_error) << "exact " << exact;
  o.task.estimator = mc::Estimator::kSubsetSimulation;
  ASSERT_TRUE(o.validationError());
  EXPECT_EQ(o.validationError()->field, "task.estimator");
  EXPECT_EQ(o.validationError()->value, "subset");
}

// With coupled arms the mixture lives in the joint space with its shared block: the importance-sampled
// first passages of the waypoints task (coupling 0.5, 51 steps) agree with a crude run of 2e6 samples
// within 4 combined standard errors.
TEST(Task, ImportanceSamplingOfCoupledArmsAgreesWithCrudeSampling) {
  json j = json::parse(readInputFile(std::string(MMREL_SOURCE_DIR) + "/examples/trajectory-waypoints.json"));
  j["correlation"]["input_coupling"] = 0.5;
  for (auto& arm : j["arms"]) arm["trajectory"]["steps"] = 51;
  const Scenario s = parseScenario(j.dump(), "coupled waypoints");
  mc::VerifyOptions o;
  o.estimator = mc::Estimator::kCrude;
  o.setSamples(1000);
  o.task.samples = 2'000'000;
  const mc::VerificationReport crude = mc::verify(s, o);
  o.task.samples = 200'000;
  o.task.estimator = mc::Estimator::kImportanceSampling;
  const mc::VerificationReport is = mc::verify(s, o);
  ASSERT_TRUE(crude.task && is.task);
  std::vector<std::pair<const mc::FigureVerification*, const mc::FigureVerification*>> figures = {
      {crude.task->find(SystemKind::kSeries), is.task->find(SystemKind::kSeries)}};
  for (int a = 0; a < 3; ++a)
    figures.emplace_back(crude.task->component(ComponentId{a}), is.task->component(ComponentId{a}));
  for (const auto& [c, i] : figures) {
    ASSERT_TRUE(c->sampled && i->sampled && i->crude_first_passage);
    const mc::Estimate &ce = c->estimate, &ie = i->estimate;
    EXPECT_EQ(ie.estimator, mc::Estimator::kImportanceSampling);
    EXPECT_LT(ie.cov, 0.05) << i->figure.name;
    if (ce.failures < 100) continue;  // R3: too rare for the crude reference
    EXPECT_NEAR(ie.p, ce.p, 4.0 * std::hypot(ie.standard_error, ce.standard_error)) << i->figure.name;
  }
}

// Clearances drawn afresh at every step: the steps are independent, 1 - (1 - P)^K.
TEST(Task, IndependentClearancesGiveTheProductOfTheSteps) {
  const double p = oneJointStepPf();
  ASSERT_NEAR(p, 0.05, 0.005);
  const Scenario s = oneJointArm({{"clearance", "independent"}}, 10);
  const mc::Estimate e = firstPassageOf(s, 400'000);
  const double exact = 1.0 - std::pow(1.0 - p, 10);
  EXPECT_NEAR(e.p, exact, 4.0 * e.standard_error) << "exact " << exact;
  // Analytically: each step's new failures are P (1 - P), and the bounds from every pair of the 10
  // steps (Ditlevsen, Kounias, Hunter, LP) hold the exact union, the LP the narrowest of them.
  const TaskReliability a = analyzeTaskReliability(s, computeTaskGeometry(s, computeSystemGeometry(s)));
  const TaskComponentReliability& arm = a.components[0];
  for (std::size_t k = 1; k < 10; ++k)
    EXPECT_NEAR(arm.new_failures[k], p * (1.0 - p), 4.0 * arm.new_failures_error[k]) << "step " << k;
  ASSERT_EQ(arm.first_passage.size(), 5u);  // first_order, narrow_best_order, kounias, hunter, lp
  for (const NamedInterval& n : arm.first_passage) {
    EXPECT_LE(n.interval.lower, exact) << n.name();
    EXPECT_GE(n.interval.upper, exact) << n.name();
  }
  const Interval lp = boundOf(arm.first_passage, BoundMethod::kLp);
  const Interval hunter = boundOf(arm.first_passage, BoundMethod::kHunter);
  EXPECT_LE(lp.upper - lp.lower, hunter.upper - hunter.lower + 1e-12);
  EXPECT_LT(hunter.upper, boundOf(arm.first_passage, BoundMethod::kFirstOrder).upper);
  // Fresh clearances make the error process jump: no outcrossing rate, said why.
  EXPECT_FALSE(arm.outcrossing.applies);
  EXPECT_NE(arm.outcrossing.reason.find("not differentiable"), std::string::npos);
  // Fixed in time, the same arm fails at every step or at none.
  const mc::Estimate fixed = firstPassageOf(oneJointArm({{"clearance", "fixed"}}, 10), 400'000);
  EXPECT_NEAR(fixed.p, p, 4.0 * fixed.standard_error);
}

// Correlated (AR(1)) over two steps dt = 1 s apart with tau = 1 s: the clearances are bivariate normal
// with correlation exp(-1), P = 1 - P(|Z1| <= c, |Z2| <= c).
TEST(Task, CorrelatedClearancesFollowTheBivariateNormal) {
  double c = 0.0;
  oneJointStepPf(&c);
  const double r = std::exp(-1.0);
  const double inside =
      bivariateNormalCdf(c, c, r) - 2.0 * bivariateNormalCdf(c, -c, r) + bivariateNormalCdf(-c, -c, r);
  const mc::Estimate e =
      firstPassageOf(oneJointArm({{"clearance", "correlated"}, {"correlation_time", 1.0}}, 2), 1'000'000);
  EXPECT_NEAR(e.p, 1.0 - inside, 4.0 * e.standard_error) << "exact " << 1.0 - inside;
  // Two steps: P(E_1 U E_2) = P + P(E_2 \ E_1) exactly, with P(E_2 \ E_1) = (1 - P) - inside.
  const double p = oneJointStepPf();
  const Scenario s = oneJointArm({{"clearance", "correlated"}, {"correlation_time", 1.0}}, 2);
  const TaskReliability a = analyzeTaskReliability(s, computeTaskGeometry(s, computeSystemGeometry(s)));
  const TaskComponentReliability& arm = a.components[0];
  EXPECT_NEAR(arm.new_failures[1], 1.0 - p - inside, 4.0 * arm.new_failures_error[1]);
  for (const NamedInterval& n : arm.first_passage) {  // two events: every pair method is exact
    if (n.method == BoundMethod::kFirstOrder) continue;
    EXPECT_LE(n.interval.lower, 1.0 - inside) << n.name();
    EXPECT_GE(n.interval.upper, 1.0 - inside) << n.name();
    EXPECT_LT(n.interval.upper - n.interval.lower, 0.01 * (1.0 - inside)) << n.name();
  }
  // Between the fixed (one step) and the independent (two) values.
  EXPECT_GT(1.0 - inside, p);
  EXPECT_LT(1.0 - inside, 1.0 - (1.0 - p) * (1.0 - p));
}

}  // namespace
}  // namespace mmrel
