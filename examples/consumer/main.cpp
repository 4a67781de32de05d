// Uses mmrel as a library: the paper's system, the analytic bounds, and the sampler
// (options in, summary out). Prints one line and exits 0 if the sampled series probability is a
// probability and the run used the samples it was asked for.
#include <cstdio>

#include "mmrel/core/scenario.hpp"
#include "mmrel/core/system_geometry.hpp"
#include "mmrel/core/system_reliability.hpp"
#include "mmrel/mc/sampler.hpp"

int main() {
  const mmrel::Scenario scenario = mmrel::defaultScenario();
  const mmrel::SystemGeometry geometry = mmrel::computeSystemGeometry(scenario);
  const mmrel::SystemReliability analytic = mmrel::analyzeSystemReliability(scenario, geometry);

  mmrel::mc::SamplerOptions options;
  options.samples = 1 << 20;
  options.seed = 2026;
  const mmrel::mc::SamplerSummary summary =
      mmrel::mc::runSampler(mmrel::mc::makeVerificationSystem(scenario, geometry), options);

  std::printf("series: analytic narrow [%.4e, %.4e], sampled %.4e [%.4e, %.4e], %llu samples on %d threads\n",
              analytic.series.narrow.lower, analytic.series.narrow.upper, summary.series.p,
              summary.series.interval.lower, summary.series.interval.upper,
              static_cast<unsigned long long>(summary.samples), summary.threads_used);
  const bool ok = summary.samples == options.samples && summary.series.p >= 0.0 && summary.series.p <= 1.0;
  return ok ? 0 : 1;
}
