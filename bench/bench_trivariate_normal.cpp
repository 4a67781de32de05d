// The trivariate normal CDF: time per call of the conditional integral (one Gauss-Kronrod quadrature of
// Phi2 over the peak region), in the bulk, in the tails, near singular matrices, and the reductions.
#include <benchmark/benchmark.h>

#include <array>

#include "mmrel/core/normal/trivariate_normal.hpp"

namespace {

struct Point {
  double h1, h2, h3, r12, r13, r23;
};

template <std::size_t N>
void runTrivariate(benchmark::State& state, const std::array<Point, N>& points) {
  std::size_t i = 0;
  for (auto _ : state) {
    const Point& p = points[i];
    benchmark::DoNotOptimize(mmrel::trivariateNormalCdf(p.h1, p.h2, p.h3, p.r12, p.r13, p.r23));
    i = i + 1 == N ? 0 : i + 1;
  }
}

// Results of order 1e-3 to 1: moderate limits, correlations of either sign.
void BM_TrivariateBulk(benchmark::State& state) {
  static constexpr std::array<Point, 6> kPoints = {{{0.5, -0.3, 1.0, 0.1, 0.2, 0.3},
                                                    {1.0, 2.0, 0.0, 0.5, 0.5, 0.5},
                                                    {-1.0, 0.5, 2.5, 0.8, -0.4, -0.5},
                                                    {0.0, 0.0, 0.0, -0.3, -0.3, -0.3},
                                                    {-1.5, -0.5, 1.0, 0.9, 0.6, 0.3},
                                                    {2.5, 1.0, -0.5, 0.3, -0.6, 0.2}}};
  runTrivariate(state, kPoints);
}
BENCHMARK(BM_TrivariateBulk);

// Small results (1e-8 to 1e-241): the tails, where Phi2 takes its relative-accuracy path.
void BM_TrivariateSmallProbability(benchmark::State& state) {
  static constexpr std::array<Point, 5> kPoints = {{{-3.0, -3.0, -3.0, 0.5, 0.5, 0.5},
                                                    {-6.0, -6.0, -6.0, 0.95, 0.95, 0.95},
                                                    {-6.0, -3.0, 1.0, -0.3, -0.3, -0.3},
                                                    {-6.0, -6.0, -6.0, -0.45, -0.45, -0.45},
                                                    {1.0, -0.5, -6.0, -0.9, 0.9, -0.85}}};
  runTrivariate(state, kPoints);
}
BENCHMARK(BM_TrivariateSmallProbability);

// Nearly singular and singular matrices (sharp steps and kinks in the integrand).
void BM_TrivariateNearlySingular(benchmark::State& state) {
  static constexpr std::array<Point, 4> kPoints = {{{2.5, -1.0, -1.0, 0.999, 0.5, 0.5},
                                                    {0.5, 1.0, -0.5, -0.5, -0.5, -0.5},
                                                    {-1.0, 0.0, 1.0, 0.0, -0.3, 0.95},
                                                    {0.5, 0.5, 0.5, 0.9999999, 0.5, 0.5}}};
  runTrivariate(state, kPoints);
}
BENCHMARK(BM_TrivariateNearlySingular);

// The paper's three arms together at rho = 0.8: P(E1 E2 E3) = Phi3(-3.0564, -3.1241, -3.0124; 0.8).
void BM_TrivariatePaper(benchmark::State& state) {
  for (auto _ : state) {
    benchmark::DoNotOptimize(mmrel::trivariateNormalCdf(-3.0564, -3.1241, -3.0124, 0.8, 0.8, 0.8));
  }
}
BENCHMARK(BM_TrivariatePaper);

// Exact reductions: an independent variable (a product with Phi2) and r12 = 1 (one Phi2).
void BM_TrivariateReductions(benchmark::State& state) {
  static constexpr std::array<Point, 2> kPoints = {
      {{0.5, -0.3, 1.0, 0.0, 0.0, 0.6}, {0.5, -0.3, 1.0, 1.0, 0.4, 0.4}}};
  runTrivariate(state, kPoints);
}
BENCHMARK(BM_TrivariateReductions);

}  // namespace
