// Joint failure probabilities of the first-order model (core/joint_exceedance.hpp) on 1 and 2 threads:
// a pair (product rules over both blocks' directions) and a triple (Laplace inversion) of the paper's arms
// R1, R2, R3 with input coupling 0.5 at delta = 8.5 mm, and the whole analysis of that coupled scenario
// (three pairs and a triple for the series system, the pair of its two followers).
#include <vector>

#include <nlohmann/json.hpp>

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include "mmrel/core/analysis/system_reliability.hpp"
#include "mmrel/core/first_order/arm_reliability.hpp"
#include "mmrel/core/first_order/joint_exceedance.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/io/scenario.hpp"
#include "mmrel/mc/validation/default_scenario.hpp"

namespace {

constexpr double kCoupling = 0.5;

mmrel::Scenario coupledScenario() {
  nlohmann::json j = nlohmann::json::parse(mmrel::defaultScenarioText());
  j["correlation"] = {{"rho", "derived"}, {"input_coupling", kCoupling}};
  return mmrel::parseScenario(j.dump());
}

Eigen::MatrixXd paperCovariance(int arms) {
  const mmrel::Scenario s = mmrel::defaultScenario();
  std::vector<mmrel::FirstOrderError> errors;
  std::vector<int> arm_of;
  for (int a = 0; a < arms; ++a) {
    const mmrel::ArmSpec& arm = s.arms[static_cast<std::size_t>(a)];
    const mmrel::RobotSpec& robot = s.robotOf(arm);
    errors.push_back(mmrel::firstOrderError(robot.model(), robot.random, arm.q));
    arm_of.push_back(a);
  }
  std::vector<const mmrel::FirstOrderError*> pointers;
  for (const mmrel::FirstOrderError& e : errors) pointers.push_back(&e);
  return mmrel::jointErrorCovariance(pointers, arm_of, kCoupling);
}

tbb::global_control threads(const benchmark::State& state) {
  return tbb::global_control(tbb::global_control::max_allowed_parallelism,
                             static_cast<std::size_t>(state.range(0)));
}

void run(benchmark::State& state, int arms) {
  const tbb::global_control limit = threads(state);
  const Eigen::MatrixXd covariance = paperCovariance(arms);
  for (auto _ : state) benchmark::DoNotOptimize(mmrel::jointErrorNormExceedance(covariance, 8.5));
}

void BM_ModelPairCoupled(benchmark::State& state) {
  run(state, 2);
}
void BM_ModelTripleCoupled(benchmark::State& state) {
  run(state, 3);
}

void BM_CoupledScenarioAnalysis(benchmark::State& state) {
  const tbb::global_control limit = threads(state);
  const mmrel::Scenario s = coupledScenario();
  const mmrel::SystemGeometry g = mmrel::computeSystemGeometry(s);
  for (auto _ : state) benchmark::DoNotOptimize(mmrel::analyzeSystemReliability(s, g));
}

BENCHMARK(BM_ModelPairCoupled)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ModelTripleCoupled)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CoupledScenarioAnalysis)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
