// libFuzzer harness: the sensitivity question. The first 9 bytes choose a scale s of the tolerances
// (8 bytes, mapped into [1/16, 16], the range the design question searches around the paper's example)
// and which sigmas it scales (the clearances, or every sigma); the rest is a scenario. Every component's
// linear-exact Pf and its sensitivities dPf/dsigma must be finite, the Pf in [0, 1], and each
// sensitivity at least 0 (a larger sigma never makes the error norm smaller in distribution).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string_view>

#include "mmrel/core/base/error.hpp"
#include "pipeline.hpp"

namespace {

constexpr std::size_t kMaxArms = 4;
constexpr std::size_t kMaxBytes = 16384;

// A scale in [1/16, 16], log-uniform in the fuzzer's 8 bytes.
double scaleOf(const std::uint8_t* bytes) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, bytes, sizeof bits);
  return std::exp2(8.0 * (static_cast<double>(bits >> 11) * 0x1.0p-53) - 4.0);
}

void scaleTolerances(mmrel::Scenario& scenario, double s, bool all) {
  for (auto& [name, robot] : scenario.robots) {
    robot.random.sigma_clearance *= s;
    if (!all) continue;
    robot.random.sigma_a *= s;
    robot.random.sigma_d *= s;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 9 || size > kMaxBytes) return -1;
  const double s = scaleOf(data);
  const bool all = (data[8] & 1) != 0;
  std::optional<mmrel::Scenario> parsed =
      mmrel::fuzz::parsedScenario(std::string_view(reinterpret_cast<const char*>(data + 9), size - 9));
  if (!parsed) return 0;  // refused with a message: the contract for bad input
  mmrel::Scenario& scenario = *parsed;
  if (scenario.arms.size() > kMaxArms) return -1;
  scaleTolerances(scenario, s, all);
  try {
    const mmrel::SystemReliability r = mmrel::analyzeSystemReliability(
        scenario, mmrel::computeSystemGeometry(scenario), mmrel::fuzz::smallBudget());
    for (const mmrel::SystemAnalysis& a : r.systems) {
      for (const mmrel::ComponentReliability& c : a.components) {
        const std::string name = scenario.componentName(c.component.id);
        mmrel::fuzz::requireProbability(name + " linear_exact.pf", c.reliability.linear_exact.pf);
        for (const mmrel::InputSensitivity& k : c.sensitivities) {
          if (!std::isfinite(k.dpf_dsigma) || k.dpf_dsigma < -1e-12)
            mmrel::fuzz::violation(name + " dPf/dsigma of " + k.name, k.dpf_dsigma);
          if (!std::isfinite(k.elasticity))
            mmrel::fuzz::violation(name + " elasticity of " + k.name, k.elasticity);
        }
      }
      mmrel::fuzz::requireMethods(a.system.name, a.methods);
    }
  } catch (const mmrel::InputError&) {
  } catch (const mmrel::UnreachablePoseError&) {
  }
  return 0;
}
