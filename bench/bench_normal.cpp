// Normal probabilities: Phi, its inverse, and Phi2 in its two regimes (Genz's formula where the result is
// at least 1e-3, the Gauss-Kronrod conditional integral below).
#include <benchmark/benchmark.h>

#include <array>

#include "mmrel/core/normal/bivariate_normal.hpp"
#include "mmrel/core/normal/normal.hpp"

namespace {

struct Point {
  double h, k, rho;
};

template <std::size_t N>
void runBivariate(benchmark::State& state, const std::array<Point, N>& points) {
  std::size_t i = 0;
  for (auto _ : state) {
    const Point& p = points[i];
    benchmark::DoNotOptimize(mmrel::bivariateNormalCdf(p.h, p.k, p.rho));
    i = i + 1 == N ? 0 : i + 1;
  }
}

// Results >= 1e-3: Genz's Drezner-Wesolowsky formula with 6, 12 and 20 Gauss-Legendre points.
void BM_BivariateGenzRegion(benchmark::State& state) {
  static constexpr std::array<Point, 6> kPoints = {{{0.5, -0.3, 0.1},
                                                    {1.0, 2.0, 0.5},
                                                    {-1.0, 0.5, 0.8},
                                                    {0.0, 0.0, -0.9},
                                                    {-2.0, -1.5, 0.95},
                                                    {2.0, 3.0, -0.99}}};
  runBivariate(state, kPoints);
}
BENCHMARK(BM_BivariateGenzRegion);

// Results < 1e-3: the relative-accuracy path (far tails, strong correlations, the paper's values).
void BM_BivariateSmallProbability(benchmark::State& state) {
  static constexpr std::array<Point, 6> kPoints = {{{-3.0564, -3.1241, 0.8},
                                                    {-8.0, -8.0, 0.999},
                                                    {-8.0, -5.0, 0.5},
                                                    {-20.0, -12.0, -0.2},
                                                    {-37.0, -37.0, 0.9},
                                                    {-0.5, -0.5, -0.999}}};
  runBivariate(state, kPoints);
}
BENCHMARK(BM_BivariateSmallProbability);

// The paper's joint failure probability P_f12 = Phi2(-3.0564, -3.1241; 0.8).
void BM_BivariatePaperPf12(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(mmrel::bivariateNormalCdf(-3.0564, -3.1241, 0.8));
}
BENCHMARK(BM_BivariatePaperPf12);

void BM_NormalCdf(benchmark::State& state) {
  double x = -3.0564;
  for (auto _ : state) {
    benchmark::DoNotOptimize(mmrel::normalCdf(x));
    x = x < -30.0 ? -3.0564 : x - 1.0;
  }
}
BENCHMARK(BM_NormalCdf);

void BM_NormalQuantile(benchmark::State& state) {
  double p = 1e-3;
  for (auto _ : state) {
    benchmark::DoNotOptimize(mmrel::normalQuantile(p));
    p = p < 1e-290 ? 1e-3 : p * 1e-10;
  }
}
BENCHMARK(BM_NormalQuantile);

}  // namespace
