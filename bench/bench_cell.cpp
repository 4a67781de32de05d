// The cell as built (issue 30's floor: 2e6 cell samples per second on one core, 5e6 the aim):
// samples of examples/cell-paper.json (3 arms, two calibrations of 4 touches each) through the exact
// scalar path, one thread, and the first-order model.
#include <benchmark/benchmark.h>

#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "mmrel/core/cell/cell_first_order.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/io/scenario.hpp"
#include "mmrel/mc/estimators/cell_sampler.hpp"

namespace {

mmrel::Scenario cellPaper() {
  std::ifstream in(std::string(MMREL_SOURCE_DIR) + "/examples/cell-paper.json");
  return mmrel::parseScenario(nlohmann::json::parse(in).dump(), "bench");
}

void BM_CellSamplesOneThread(benchmark::State& state) {
  const mmrel::Scenario s = cellPaper();
  const mmrel::CellModel model(s, mmrel::computeSystemGeometry(s));
  const auto samples = static_cast<std::uint64_t>(state.range(0));
  for (auto _ : state)
    benchmark::DoNotOptimize(
        mmrel::mc::sampleCell(model, s.delta, samples, 0.95, mmrel::mc::RunControl::of(1, 1)));
  state.counters["cell_samples_per_second"] = benchmark::Counter(
      static_cast<double>(samples) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CellSamplesOneThread)->Arg(20000)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CellFirstOrderModel(benchmark::State& state) {
  const mmrel::Scenario s = cellPaper();
  const mmrel::CellModel model(s, mmrel::computeSystemGeometry(s));
  for (auto _ : state) benchmark::DoNotOptimize(mmrel::cellFirstOrderModel(model, s.delta));
}
BENCHMARK(BM_CellFirstOrderModel)->Unit(benchmark::kMillisecond);

}  // namespace
