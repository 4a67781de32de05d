#include "mmrel/mc/task.hpp"

#include <string>

#include "mmrel/core/error.hpp"

namespace mmrel::mc {

TaskLayout taskLayout(const Scenario& scenario) {
  return {scenario.arms.size(), scenario.taskTimes().size()};
}

VerificationSystem makeTaskSystem(const Scenario& scenario) {
  if (!scenario.hasTask()) throw InputError("task: no arm has a trajectory");
  const TaskLayout layout = taskLayout(scenario);
  VerificationSystem s = armsOf(scenario);  // the same arms, so the same inputs per sample
  std::vector<int> every;
  for (std::size_t a = 0; a < layout.arms; ++a)
    for (std::size_t k = 0; k < layout.steps; ++k) {
      every.push_back(static_cast<int>(s.components.size()));
      s.components.push_back({scenario.arms[a].name + "@" + std::to_string(k), static_cast<int>(a),
                              scenario.configurationAt(static_cast<int>(a), k)});
    }
  s.systems.push_back(SampledSystem::series(every));
  s.systems.back().name = "series task";
  for (std::size_t a = 0; a < layout.arms; ++a) {
    std::vector<int> steps;
    for (std::size_t k = 0; k < layout.steps; ++k) steps.push_back(layout.component(a, k));
    SampledSystem arm = SampledSystem::series(steps);
    arm.name = scenario.arms[a].name + " first passage";
    arm.kind = FigureKind::kSystem;
    s.systems.push_back(std::move(arm));
  }
  for (std::size_t k = 0; k < layout.steps; ++k) {
    std::vector<int> arms;
    for (std::size_t a = 0; a < layout.arms; ++a) arms.push_back(layout.component(a, k));
    SampledSystem step = SampledSystem::series(arms);
    step.name = "series@" + std::to_string(k);
    step.kind = FigureKind::kSystem;
    s.systems.push_back(std::move(step));
  }
  s.validate();
  return s;
}

}  // namespace mmrel::mc
