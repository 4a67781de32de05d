#include "mmrel/mc/engine/task.hpp"

#include <string>

namespace mmrel::mc {

namespace {

// A system of a kind and scope over these components, by name.
System systemOver(SystemKind kind, TaskScope scope, std::vector<ComponentId> components,
                  SystemStructure structure, std::string name) {
  return {kind, scope, std::move(name), std::move(components), std::move(structure)};
}

// The components of every path at every step, path-major (TaskLayout's order), and per path and per
// step the systems over them: each path's first passage (a series over its steps), each step's series
// (or parallel) system over the paths.
void addPaths(VerificationSystem& s, const std::vector<TaskPath>& paths, std::size_t steps, bool series,
              std::vector<ComponentId>& every, std::vector<System>& per_path, std::vector<System>& per_step) {
  std::vector<std::vector<ComponentId>> at_step(steps);
  for (const TaskPath& path : paths) {
    std::vector<ComponentId> mine;
    for (std::size_t k = 0; k < steps; ++k) {
      s.components.push_back(path[k]);
      mine.push_back(path[k].id);
      at_step[k].push_back(path[k].id);
      every.push_back(path[k].id);
    }
    const int n = static_cast<int>(mine.size());
    per_path.push_back(systemOver(SystemKind::kComponent, TaskScope::kFirstPassage, std::move(mine),
                                  SystemStructure::series(n), s.nameOf(path.front().id) + " first passage"));
  }
  const std::string kind = series ? "series@" : "parallel@";
  for (std::size_t k = 0; k < steps; ++k) {
    const int n = static_cast<int>(at_step[k].size());
    per_step.push_back(systemOver(
        series ? SystemKind::kSeries : SystemKind::kParallel, TaskScope::kAtStep, at_step[k],
        series ? SystemStructure::series(n) : SystemStructure::parallel(n), kind + std::to_string(k)));
  }
}

// The scenario's general system along the task: at step k its structure over its components at that
// step, and the system task, every minimal cut set at every step.
void addGeneralSystem(VerificationSystem& s, const Scenario& scenario, std::size_t steps) {
  const System& spec = *scenario.system;
  std::vector<ComponentId> every;  // step-major
  for (std::size_t k = 0; k < steps; ++k)
    for (const ComponentId& id : spec.components) every.push_back(id.atStep(k));
  const auto m = static_cast<int>(spec.components.size());
  std::vector<std::vector<int>> cuts;
  for (const std::vector<int>& cut : spec.structure.minimalCutSets())
    for (std::size_t k = 0; k < steps; ++k) {
      std::vector<int>& c = cuts.emplace_back();
      for (int i : cut) c.push_back(static_cast<int>(k) * m + i);  // positions in `every`
    }
  const int n = static_cast<int>(every.size());
  s.systems.push_back(systemOver(SystemKind::kGeneral, TaskScope::kFirstPassage, std::move(every),
                                 SystemStructure::cutSets(n, std::move(cuts)), spec.name + " task"));
  for (std::size_t k = 0; k < steps; ++k) {
    System at = spec.atStep(k);
    at.name = spec.name + "@" + std::to_string(k);
    s.systems.push_back(std::move(at));
  }
}

// The parallel task fails when every follower fails at one step: a cut set per step; its other reading,
// every follower fails at some step, not necessarily the same one: a link set per follower (its steps).
void addParallelTasks(VerificationSystem& s, const std::vector<ComponentId>& followers,
                      const TaskLayout& layout, std::vector<System>& passages,
                      std::vector<System>& per_step) {
  std::vector<std::vector<int>> cuts(layout.steps), links(layout.followers);
  for (std::size_t f = 0; f < layout.followers; ++f)
    for (std::size_t k = 0; k < layout.steps; ++k) {
      cuts[k].push_back(static_cast<int>(f * layout.steps + k));  // positions in `followers`
      links[f].push_back(static_cast<int>(f * layout.steps + k));
    }
  const int n = static_cast<int>(followers.size());
  s.systems.push_back(systemOver(SystemKind::kParallel, TaskScope::kFirstPassage, followers,
                                 SystemStructure::cutSets(n, cuts), "parallel task"));
  s.systems.insert(s.systems.end(), passages.begin(), passages.end());
  s.systems.insert(s.systems.end(), per_step.begin(), per_step.end());
  s.systems.push_back(systemOver(SystemKind::kParallel, TaskScope::kEachAtSomeStep, followers,
                                 SystemStructure::linkSets(n, links), "parallel, each at some step"));
}

}  // namespace

TaskLayout taskLayout(const TaskGeometry& task) {
  return {task.arms, task.followers(), task.t.size()};
}

VerificationSystem makeTaskSystem(const Scenario& scenario, const TaskGeometry& task) {
  const TaskLayout layout = taskLayout(task);
  VerificationSystem s = armsOf(scenario);  // the same arms, so the same inputs per sample
  if (scenario.time_model.clearance != ClearanceInTime::kFixed) {
    s.clearance_carry.assign(layout.steps, 0.0);
    for (std::size_t k = 1; k < layout.steps; ++k)
      s.clearance_carry[k] = scenario.time_model.carry(task.t[k] - task.t[k - 1]);
  }
  const std::vector<TaskPath> arm_paths(task.paths.begin(),
                                        task.paths.begin() + static_cast<std::ptrdiff_t>(task.arms));
  const std::vector<TaskPath> follower_paths(task.paths.begin() + static_cast<std::ptrdiff_t>(task.arms),
                                             task.paths.end());
  std::vector<ComponentId> arms, followers;
  std::vector<System> arm_passages, series_steps, follower_passages, parallel_steps;
  addPaths(s, arm_paths, layout.steps, true, arms, arm_passages, series_steps);
  addPaths(s, follower_paths, layout.steps, false, followers, follower_passages, parallel_steps);
  const int n = static_cast<int>(arms.size());
  s.systems.push_back(systemOver(SystemKind::kSeries, TaskScope::kFirstPassage, arms,
                                 SystemStructure::series(n), "series task"));
  s.systems.insert(s.systems.end(), arm_passages.begin(), arm_passages.end());
  s.systems.insert(s.systems.end(), series_steps.begin(), series_steps.end());
  if (layout.followers > 0) addParallelTasks(s, followers, layout, follower_passages, parallel_steps);
  if (scenario.system) addGeneralSystem(s, scenario, layout.steps);
  s.validate();
  return s;
}

}  // namespace mmrel::mc
