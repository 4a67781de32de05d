// Research code using an installed mmrel (find_package(mmrel)): from a scenario file to every verdict.
// Usage: consumer SCENARIO.json (examples/paper-section-4.json is the paper's example). Exits 0 when
// every figure was estimated.
#include <cstdio>

#include "mmrel/mc/verify/verify.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer SCENARIO.json\n");
    return 2;
  }
  const mmrel::Scenario scenario = mmrel::loadScenarioFile(argv[1]);
  mmrel::mc::VerifyOptions options;
  options.setSamples(1 << 20);
  const mmrel::mc::VerificationReport report = mmrel::mc::verify(scenario, options);
  for (const mmrel::mc::FigureVerification& f : report.figures) {
    for (const mmrel::mc::AnalyticCheck& c : f.checks)
      std::printf("%-12s %-20s %-10s p = %.4e\n", f.figure.name.c_str(), c.name(),
                  mmrel::mc::toString(c.verdict), f.estimate.p);
  }
  return report.figures.empty() ? 1 : 0;
}
