// The rare-event floors of the paper's system with clearance_sigma 0.05 deg, on all cores: arm R1
// (Pf ~ 4.4e-5) to CoV 2 % and the parallel system of the two followers (Pf ~ 1.6e-9) to CoV 5 %, by
// importance sampling at the design points and by subset simulation; FORM of every component.
#include <benchmark/benchmark.h>

#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/model/scenario.hpp"
#include "mmrel/mc/estimators/rare_event.hpp"
#include "mmrel/mc/validation/default_scenario.hpp"

namespace {

struct Setup {
  mmrel::mc::VerificationSystem system;
  std::vector<mmrel::mc::ComponentFormAnalysis> forms;
  std::vector<mmrel::System> figures;
};

const Setup& setup() {
  static const Setup s = [] {
    mmrel::Scenario scenario = mmrel::defaultScenario();
    scenario.robots.at("six-axis").random.sigma_clearance *= 0.1;
    Setup r;
    r.system = mmrel::mc::makeVerificationSystem(scenario, mmrel::computeSystemGeometry(scenario));
    r.forms = mmrel::mc::analyzeComponentForms(r.system);
    r.figures = mmrel::mc::figuresOf(r.system);
    return r;
  }();
  return s;
}

const mmrel::System& figure(const std::string& name) {
  for (const auto& f : setup().figures) {
    if (f.name == name) return f;
  }
  throw std::runtime_error(name);
}

void run(benchmark::State& state, const std::string& name, mmrel::mc::Estimator estimator, double target) {
  mmrel::mc::RareEventOptions o;
  o.estimator = estimator;
  o.importance.target_cov = o.subset.target_cov = target;
  o.max_samples_per_figure = 100'000'000;
  mmrel::mc::RunControl control;
  double cov = 0.0, pf = 0.0, evaluations = 0.0;
  for (auto _ : state) {
    const mmrel::mc::Estimate e =
        mmrel::mc::estimateFigure(setup().system, figure(name), setup().forms, o, control);
    cov = e.cov;
    pf = e.p;
    evaluations = static_cast<double>(e.evaluations);
    ++control.seed;  // a fresh seed each repetition
  }
  state.counters["pf"] = pf;
  state.counters["cov"] = cov;
  state.counters["evaluations"] = evaluations;
}

void BM_FormEveryComponent(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(mmrel::mc::analyzeComponentForms(setup().system));
}
BENCHMARK(BM_FormEveryComponent)->Unit(benchmark::kMillisecond);

void BM_ImportanceSamplingR1(benchmark::State& state) {
  run(state, "R1", mmrel::mc::Estimator::kImportanceSampling, 0.02);
}
BENCHMARK(BM_ImportanceSamplingR1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ImportanceSamplingParallel(benchmark::State& state) {
  run(state, "parallel", mmrel::mc::Estimator::kImportanceSampling, 0.05);
}
BENCHMARK(BM_ImportanceSamplingParallel)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SubsetSimulationR1(benchmark::State& state) {
  run(state, "R1", mmrel::mc::Estimator::kSubsetSimulation, 0.05);
}
BENCHMARK(BM_SubsetSimulationR1)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_SubsetSimulationParallel(benchmark::State& state) {
  run(state, "parallel", mmrel::mc::Estimator::kSubsetSimulation, 0.05);
}
BENCHMARK(BM_SubsetSimulationParallel)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
