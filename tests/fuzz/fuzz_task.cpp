// libFuzzer harness: a scenario with trajectories (a leader's, an arm's, waypoints or samples, a time
// model) through the task geometry (the followers' IK along the path, the 45-degree step check) and
// the task's analytic report at a small budget. Inputs without a task are not kept in the corpus.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

#include "mmrel/core/base/error.hpp"
#include "pipeline.hpp"

namespace {

constexpr std::size_t kMaxArms = 4;
constexpr std::size_t kMaxBytes = 16384;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > kMaxBytes) return -1;
  std::optional<mmrel::Scenario> parsed =
      mmrel::fuzz::parsedScenario(std::string_view(reinterpret_cast<const char*>(data), size));
  if (!parsed) return 0;  // refused with a message: the contract for bad input
  mmrel::Scenario& scenario = *parsed;
  if (scenario.arms.size() > kMaxArms || !scenario.hasTask()) return -1;
  try {
    if (!mmrel::fuzz::checkTask(scenario, mmrel::computeSystemGeometry(scenario))) return -1;
  } catch (const mmrel::InputError&) {
  } catch (const mmrel::UnreachablePoseError&) {
  }
  return 0;
}
