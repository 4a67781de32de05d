// Forward kinematics, Jacobian and inverse kinematics of the paper's arm (the analytic path, Eigen).
#include <benchmark/benchmark.h>

#include "mmrel/core/kinematics/arm.hpp"
#include "mmrel/core/kinematics/ik.hpp"
#include "mmrel/core/model/scenario.hpp"
#include "mmrel/mc/validation/default_scenario.hpp"

namespace {

const mmrel::Scenario& paper() {
  static const mmrel::Scenario s = mmrel::defaultScenario();
  return s;
}

void BM_ForwardKinematics(benchmark::State& state) {
  const mmrel::ArmModel model = paper().robots.at("six-axis").model();
  mmrel::ArmData data(model);
  const Eigen::VectorXd q = paper().arms[0].q;
  for (auto _ : state) {
    mmrel::forwardKinematics(model, data, q);
    benchmark::DoNotOptimize(data.tool_pose);
  }
}
BENCHMARK(BM_ForwardKinematics);

void BM_RandomInputJacobian(benchmark::State& state) {
  const mmrel::ArmModel model = paper().robots.at("six-axis").model();
  mmrel::ArmData data(model);
  mmrel::forwardKinematics(model, data, paper().arms[0].q);
  for (auto _ : state) benchmark::DoNotOptimize(mmrel::randomInputJacobian(model, data));
}
BENCHMARK(BM_RandomInputJacobian);

void BM_ClosedFormIkAllBranches(benchmark::State& state) {
  const mmrel::ArmModel model = paper().robots.at("six-axis").model();
  const mmrel::Transform target = mmrel::toolPose(model, paper().arms[1].q);
  for (auto _ : state) benchmark::DoNotOptimize(mmrel::closedFormIk(model, target));
}
BENCHMARK(BM_ClosedFormIkAllBranches);

}  // namespace
