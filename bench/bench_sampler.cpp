// The production kernel against the straightforward scalar path, on the paper's 6-axis arm (R1 at its
// desired configuration), and the sampler on 1 and 2 threads. Items are arm-samples.
#include <benchmark/benchmark.h>

#include "kernel_benchmark.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/model/scenario.hpp"
#include "mmrel/mc/engine/detail/kernel.hpp"
#include "mmrel/mc/engine/task.hpp"
#include "mmrel/mc/estimators/sampler.hpp"
#include "mmrel/mc/validation/default_scenario.hpp"
#include "paper_arm.hpp"
#include "scalar_reference.hpp"

namespace {

using namespace mmrel;

// One core: the kernel on consecutive blocks.
void BM_ProductionKernel(benchmark::State& state) {
  bench::kernelOnConsecutiveBlocks(state);
}
BENCHMARK(BM_ProductionKernel)->Unit(benchmark::kMillisecond);

// One core: std::mt19937_64 + std::normal_distribution + Eigen 4x4 products per joint.
void BM_ScalarReference(benchmark::State& state) {
  const Scenario s = defaultScenario();
  const RobotSpec& robot = s.robotOf(s.arms[0]);
  const ArmModel model = robot.model();
  const std::uint64_t samples = 1 << 16;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        mc::scalarReferenceFailures(model, robot.random, s.arms[0].q, s.delta, samples, seed++));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * samples));
}
BENCHMARK(BM_ScalarReference)->Unit(benchmark::kMillisecond);

// The whole sampler (TBB, block reduction) on the one-arm system, by thread count.
void BM_SamplerThreads(benchmark::State& state) {
  const mc::VerificationSystem system = bench::paperArmR1();
  mc::SamplerOptions options;
  mc::RunControl options_run;
  options.samples = 1 << 25;
  options_run.threads = static_cast<int>(state.range(0));
  for (auto _ : state)
    benchmark::DoNotOptimize(mc::runSampler(system, options, options_run).tally.system_failures);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * options.samples));
}
BENCHMARK(BM_SamplerThreads)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The default scenario: 3 arms at their desired configurations and 2 followers (5 components); with
// scores, also the sampled sensitivities (every figure's input scores over its failing samples): the
// default scenario is their hard case, where most samples fail most of its 11 figures.
void samplePaperSystem(benchmark::State& state, bool scores) {
  const Scenario s = defaultScenario();
  const mc::VerificationSystem system = mc::makeVerificationSystem(s, computeSystemGeometry(s));
  mc::SamplerOptions options;
  mc::RunControl options_run;
  options.samples = 1 << 23;
  options_run.threads = static_cast<int>(state.range(0));
  options.sampled_sensitivities = scores;
  for (auto _ : state)
    benchmark::DoNotOptimize(mc::runSampler(system, options, options_run).tally.system_failures);
  state.SetItemsProcessed(
      static_cast<std::int64_t>(state.iterations() * options.samples * system.components.size()));
}
void BM_SamplerPaperSystem(benchmark::State& state) {
  samplePaperSystem(state, false);
}
BENCHMARK(BM_SamplerPaperSystem)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
void BM_SamplerPaperSystemWithScores(benchmark::State& state) {
  samplePaperSystem(state, true);
}
BENCHMARK(BM_SamplerPaperSystemWithScores)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// A task: the paper's 3 arms along quintic waypoints in 201 steps (examples/trajectory-waypoints.json,
// inlined so that the benchmark needs no file), every step of every arm per sample. Items are step
// evaluations, to compare with the arm-samples of BM_SamplerPaperSystem.
void BM_SamplerTask(benchmark::State& state) {
  Scenario s = defaultScenario();
  if (state.range(1) == 1) s.time_model.clearance = ClearanceInTime::kIndependent;
  s.leader.reset();
  s.contacts.clear();
  for (ArmSpec& arm : s.arms) {
    Eigen::VectorXd end = arm.q;
    end.head(3) += Eigen::Vector3d(0.5, -0.2, 0.3);
    arm.trajectory = interpolateWaypoints({arm.q, end}, TrajectoryProfile::kQuintic, 201, 20.0);
  }
  const mc::VerificationSystem system =
      mc::makeTaskSystem(s, computeTaskGeometry(s, computeSystemGeometry(s)));
  mc::SamplerOptions options;
  mc::RunControl options_run;
  options.samples = 1 << 17;
  options_run.threads = static_cast<int>(state.range(0));
  for (auto _ : state)
    benchmark::DoNotOptimize(mc::runSampler(system, options, options_run).tally.system_failures);
  state.SetItemsProcessed(
      static_cast<std::int64_t>(state.iterations() * options.samples * system.components.size()));
}
// Second argument 1: clearances drawn afresh at every step (6 more normals per arm and step).
BENCHMARK(BM_SamplerTask)
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
