// libFuzzer harness: a scenario file through parsing, validation, the geometry (calibration, IK of the
// followers) and the analytic report. Accepted inputs must give finite probabilities in [0, 1].
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

#include "mmrel/core/analysis/system_reliability.hpp"
#include "mmrel/core/analysis/task_reliability.hpp"
#include "mmrel/core/base/error.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/io/scenario.hpp"
#include "pipeline.hpp"

namespace {

// More arms make each run seconds long (pairs, triples, the LP): the limits of those are tested on
// their own; here the parser and the pipeline's handling of odd values are the target.
constexpr std::size_t kMaxArms = 5;
constexpr std::size_t kMaxBytes = 16384;

// Every system of the analysis: its components' and pairs' probabilities and its intervals.
void checkAnalysis(const mmrel::Scenario& scenario, const mmrel::SystemAnalysis& a) {
  using mmrel::fuzz::requireProbability;
  const std::string system = a.system.name;
  for (const mmrel::ComponentReliability& c : a.components) {
    const std::string name = system + " " + scenario.componentName(c.component.id);
    requireProbability(name + " fosm.pf", c.reliability.fosm.pf);
    requireProbability(name + " linear_exact.pf", c.reliability.linear_exact.pf);
  }
  for (const mmrel::PairFailure& p : a.pairs) requireProbability(system + " pair pf", p.pf);
  mmrel::fuzz::requireProbabilities(a.probabilities);
  mmrel::fuzz::requireMethods(system, a.methods);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > kMaxBytes) return -1;  // not added to the corpus
  std::optional<mmrel::Scenario> parsed =
      mmrel::fuzz::parsedScenario(std::string_view(reinterpret_cast<const char*>(data), size));
  if (!parsed) return 0;  // refused with a message: the contract for bad input
  mmrel::Scenario& scenario = *parsed;
  if (scenario.arms.size() > kMaxArms) return -1;
  try {
    const mmrel::SystemGeometry geometry = mmrel::computeSystemGeometry(scenario);
    const mmrel::SystemReliability r =
        mmrel::analyzeSystemReliability(scenario, geometry, mmrel::fuzz::smallBudget());
    for (const mmrel::SystemAnalysis& a : r.systems) checkAnalysis(scenario, a);
    const mmrel::SystemAnalysis* series = r.find(mmrel::SystemKind::kSeries);
    const mmrel::SystemAnalysis* parallel = r.find(mmrel::SystemKind::kParallel);
    if (parallel != nullptr) mmrel::fuzz::requireSeriesAndParallel(*series->series, *parallel->parallel);
    mmrel::fuzz::checkTask(scenario, geometry);
  } catch (const mmrel::InputError&) {
  } catch (const mmrel::UnreachablePoseError&) {
  }
  return 0;
}
