// System bounds for m = 3, 8, 16 components: the classic (Cornell, Ditlevsen), the improved
// (best-order Ditlevsen, Kounias, Hunter) and the LP bounds (GLPK, 2^m variables).
#include <benchmark/benchmark.h>

#include "mmrel/core/bounds/bound_methods.hpp"
#include "mmrel/core/bounds/improved_bounds.hpp"
#include "mmrel/core/bounds/lp_bounds.hpp"
#include "mmrel/core/bounds/system_bounds.hpp"

namespace {

mmrel::ComponentProbabilities components(int m) {
  const Eigen::VectorXd beta = Eigen::VectorXd::LinSpaced(m, 2.8, 3.3);
  return mmrel::normalComponentProbabilities(beta, mmrel::commonCorrelation(m, 0.8));
}

void BM_ClassicBounds(benchmark::State& state) {
  const mmrel::ComponentProbabilities p = components(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    benchmark::DoNotOptimize(mmrel::seriesBounds(p));
    benchmark::DoNotOptimize(mmrel::parallelBounds(p));
  }
}
BENCHMARK(BM_ClassicBounds)->Arg(3)->Arg(8)->Arg(16);

void BM_ImprovedBounds(benchmark::State& state) {
  const mmrel::ComponentProbabilities p = components(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    benchmark::DoNotOptimize(mmrel::seriesMethodBounds(p));
    benchmark::DoNotOptimize(mmrel::parallelMethodBounds(p));
  }
}
BENCHMARK(BM_ImprovedBounds)->Arg(3)->Arg(8)->Arg(16)->Unit(benchmark::kMillisecond);

void BM_LpSeriesBounds(benchmark::State& state) {
  const mmrel::ComponentProbabilities p = components(static_cast<int>(state.range(0)));
  for (auto _ : state)
    benchmark::DoNotOptimize(
        mmrel::lpBounds(p, mmrel::SystemStructure::series(static_cast<int>(state.range(0)))));
}
BENCHMARK(BM_LpSeriesBounds)->Arg(3)->Arg(8)->Arg(16)->Unit(benchmark::kMillisecond);

void BM_LpParallelBounds(benchmark::State& state) {
  const int m = static_cast<int>(state.range(0));
  const mmrel::ComponentProbabilities p = components(m);
  for (auto _ : state) benchmark::DoNotOptimize(mmrel::lpBounds(p, mmrel::SystemStructure::parallel(m)));
}
BENCHMARK(BM_LpParallelBounds)->Arg(3)->Arg(8)->Arg(16)->Unit(benchmark::kMillisecond);

// lp3: the LP with the m(m-1)(m-2)/6 trivariate probabilities as well (computed once, outside the loop).
void BM_Lp3SeriesBounds(benchmark::State& state) {
  const int m = static_cast<int>(state.range(0));
  const mmrel::ComponentProbabilities p = components(m);
  const Eigen::VectorXd beta = Eigen::VectorXd::LinSpaced(m, 2.8, 3.3);
  const mmrel::TripleProbabilities triples =
      mmrel::normalTripleProbabilities(beta, mmrel::commonCorrelation(m, 0.8));
  for (auto _ : state)
    benchmark::DoNotOptimize(mmrel::lpBounds(p, mmrel::SystemStructure::series(m), &triples));
}
BENCHMARK(BM_Lp3SeriesBounds)->Arg(3)->Arg(8)->Arg(12)->Arg(13)->Arg(16)->Unit(benchmark::kMillisecond);

}  // namespace
