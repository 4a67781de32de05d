// The documented maxima of docs/limits.md at their limits, timed here rather than in tests: a
// 5000-step trajectory's analysis, the design question at its least target, the first-order model's
// pairs of an arm and its own follower in a 3-out-of-5 system, a general system of 16 arms, `mmrel
// bounds` at 2000 components and a scenario file of 64 MiB. (The LP bounds at 16 components:
// bench_bounds.) One iteration each: they take seconds.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "mmrel/core/analysis/system_reliability.hpp"
#include "mmrel/core/analysis/task_reliability.hpp"
#include "mmrel/core/bounds/bound_methods.hpp"
#include "mmrel/core/bounds/system_bounds.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/geometry/task_geometry.hpp"
#include "mmrel/core/io/input_file.hpp"
#include "mmrel/core/io/scenario.hpp"
#include "mmrel/mc/verify/design.hpp"

namespace {

nlohmann::json example(const std::string& name) {
  std::ifstream in(std::string(MMREL_SOURCE_DIR) + "/examples/" + name);
  return nlohmann::json::parse(in);
}

// examples/trajectory-transport.json with `steps` steps (5000: the limit).
void BM_TrajectoryAnalysis(benchmark::State& state) {
  nlohmann::json j = example("trajectory-transport.json");
  j["leader"]["trajectory"]["steps"] = state.range(0);
  j["arms"][0]["trajectory"]["steps"] = state.range(0);
  const mmrel::Scenario s = mmrel::parseScenario(j.dump(), "bench");
  const mmrel::TaskGeometry task = mmrel::computeTaskGeometry(s, mmrel::computeSystemGeometry(s));
  for (auto _ : state) benchmark::DoNotOptimize(mmrel::analyzeTaskReliability(s, task));
}
BENCHMARK(BM_TrajectoryAnalysis)->Arg(1000)->Arg(5000)->Iterations(1)->Unit(benchmark::kSecond);

// The design question for every sigma at target_pf (1e-30: the least accepted).
void BM_DesignAtTarget(benchmark::State& state) {
  const mmrel::Scenario s = mmrel::parseScenario(example("paper-section-4.json").dump(), "bench");
  mmrel::mc::DesignOptions o;
  o.target_pf = state.range(0) == 30 ? 1e-30 : 1e-6;
  o.scope = mmrel::mc::ToleranceScope::kAll;
  o.verify = false;
  for (auto _ : state) benchmark::DoNotOptimize(mmrel::mc::designToleranceScale(s, o));
}
BENCHMARK(BM_DesignAtTarget)->Arg(6)->Arg(30)->Iterations(1)->Unit(benchmark::kSecond);

// Any 3 of R1, R2, R3, R2', R3': pairs of an arm and its own follower (the block-polar pair integrals).
void BM_ThreeOfFiveWithFollowers(benchmark::State& state) {
  nlohmann::json j = example("two-out-of-three.json");
  j["system"] = {{"name", "3 of 5"}, {"k_out_of_n", {{"k", 3}, {"of", {"R1", "R2", "R3", "R2'", "R3'"}}}}};
  const mmrel::Scenario s = mmrel::parseScenario(j.dump(), "bench");
  const mmrel::SystemGeometry g = mmrel::computeSystemGeometry(s);
  for (auto _ : state) benchmark::DoNotOptimize(mmrel::analyzeSystemReliability(s, g));
}
BENCHMARK(BM_ThreeOfFiveWithFollowers)->Iterations(1)->Unit(benchmark::kSecond);

// 8 out of 16 arms (the limit of a general system: its 2^16 states), each the paper's R1.
void BM_GeneralSystemOfSixteenArms(benchmark::State& state) {
  nlohmann::json j = example("paper-section-4.json");
  const nlohmann::json arm = j["arms"][0];
  j["arms"] = nlohmann::json::array();
  j.erase("calibration");
  j.erase("leader");
  j.erase("contacts");
  nlohmann::json names = nlohmann::json::array();
  for (int i = 1; i <= 16; ++i) {
    nlohmann::json a = arm;
    char name[8];  // not "A" + std::to_string(i): GCC 12 warns of a false -Wrestrict there
    std::snprintf(name, sizeof name, "A%d", i);
    a["name"] = name;
    j["arms"].push_back(a);
    names.push_back(a["name"]);
  }
  j["system"] = {{"name", "8 of 16"}, {"k_out_of_n", {{"k", 8}, {"of", names}}}};
  const mmrel::Scenario s = mmrel::parseScenario(j.dump(), "bench");
  const mmrel::SystemGeometry g = mmrel::computeSystemGeometry(s);
  for (auto _ : state) benchmark::DoNotOptimize(mmrel::analyzeSystemReliability(s, g));
}
BENCHMARK(BM_GeneralSystemOfSixteenArms)->Iterations(1)->Unit(benchmark::kSecond);

// `mmrel bounds --beta` with kMaxBoundsComponents indices and a common rho, every method.
void BM_BoundsOfTheMostComponents(benchmark::State& state) {
  const Eigen::Index m = mmrel::kMaxBoundsComponents;
  const Eigen::VectorXd beta = Eigen::VectorXd::LinSpaced(m, 2.0, 4.0);
  const Eigen::MatrixXd rho = mmrel::commonCorrelation(static_cast<int>(m), 0.5);
  for (auto _ : state) benchmark::DoNotOptimize(mmrel::computeBounds(beta, rho, mmrel::BoundsMethods::kAll));
}
BENCHMARK(BM_BoundsOfTheMostComponents)->Iterations(1)->Unit(benchmark::kSecond);

// A scenario file of just under kMaxInputFileBytes (the paper's example and a long comment), read
// and parsed.
void BM_LargestScenarioFile(benchmark::State& state) {
  nlohmann::json j = example("paper-section-4.json");
  const std::size_t rest = mmrel::kMaxInputFileBytes - j.dump().size() - 64;
  j["_comment"] = std::string(rest, 'x');
  const std::string path = "/tmp/mmrel-bench-largest-scenario.json";
  std::ofstream(path) << j.dump();
  for (auto _ : state) benchmark::DoNotOptimize(mmrel::parseScenario(mmrel::readInputFile(path), path));
  std::remove(path.c_str());
}
BENCHMARK(BM_LargestScenarioFile)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
