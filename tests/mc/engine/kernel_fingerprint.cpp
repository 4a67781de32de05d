// Prints the tally of a fixed run of the kernel, bit for bit, so that builds for different instruction
// sets can be compared (tests/CMakeLists.txt: Kernel.SameBitsOnEveryInstructionSet).
#include <cstdio>
#include <cstring>

#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/model/scenario.hpp"
#include "mmrel/mc/engine/detail/kernel.hpp"
#include "mmrel/mc/validation/default_scenario.hpp"

int main() {
  const mmrel::Scenario scenario = mmrel::defaultScenario();
  mmrel::mc::VerificationSystem system =
      mmrel::mc::makeVerificationSystem(scenario, mmrel::computeSystemGeometry(scenario));
  system.input_coupling = 0.25;  // exercise the shared factors
  const mmrel::mc::BatchedKernel kernel(system, 12345, /*scores=*/true);
  mmrel::mc::KernelWorkspace workspace(kernel);
  mmrel::mc::Tally tally;
  kernel.evaluate(1000, 100'000 + 17, workspace, tally);
  std::printf("samples %llu series %llu parallel %llu\n", static_cast<unsigned long long>(tally.samples),
              static_cast<unsigned long long>(tally.system_failures.at(0)),
              static_cast<unsigned long long>(tally.system_failures.at(1)));
  auto bits = [](double v) {
    unsigned long long b;
    std::memcpy(&b, &v, sizeof b);
    return b;
  };
  for (std::size_t c = 0; c < tally.component_failures.size(); ++c) {
    std::printf("component %zu failures %llu sum_g %016llx sum_g2 %016llx\n", c,
                static_cast<unsigned long long>(tally.component_failures[c]), bits(tally.sum_g[c]),
                bits(tally.sum_g2[c]));
  }
  for (std::size_t p = 0; p < tally.pair_failures.size(); ++p) {
    std::printf("pair %zu failures %llu sum_gg %016llx\n", p,
                static_cast<unsigned long long>(tally.pair_failures[p]), bits(tally.sum_gg[p]));
  }
  for (std::size_t k = 0; k < tally.score_sum.size(); ++k)
    std::printf("score %zu %016llx %016llx\n", k, bits(tally.score_sum[k]), bits(tally.score_sum2[k]));
  return 0;
}
